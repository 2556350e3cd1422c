// episodes_together(): the episodes of several policies in shared SIMD blocks (a circuit per
// lane) are, to the bit, those each policy runs on its own, early stops included.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/engine.hpp"
#include "ncp/environment.hpp"
#include "ncp/network.hpp"
#include "ncp/random.hpp"
#include "ncp/rollout.hpp"
#include "ncp/task.hpp"

namespace ncp {
namespace {

// The task's circuit with every parameter moved by up to `spread` of its range (seed `seed`).
Circuit varied(const Circuit& circuit, std::uint64_t seed, double spread) {
  Random random(seed);
  auto theta = circuit.parameters();
  const auto layout = circuit.parameter_layout();
  for (std::size_t i = 0; i < theta.size(); ++i) {
    const auto& b = layout[i].bounds;
    theta[i] = std::clamp(theta[i] + spread * (b.upper - b.lower) * random.uniform(-1.0, 1.0),
                          b.lower, b.upper);
  }
  Circuit c = circuit;
  c.set_parameters(theta);
  return c;
}

void expect_same(const std::vector<EpisodeResult>& got, const std::vector<EpisodeResult>& want,
                 const std::string& where) {
  ASSERT_EQ(got.size(), want.size()) << where;
  for (std::size_t i = 0; i < got.size(); ++i) {
    SCOPED_TRACE(where + ", episode " + std::to_string(i));
    EXPECT_EQ(got[i].training_return, want[i].training_return);
    EXPECT_EQ(got[i].environment_return, want[i].environment_return);
    EXPECT_EQ(got[i].steps, want[i].steps);
    EXPECT_EQ(got[i].terminated, want[i].terminated);
    EXPECT_EQ(got[i].abandoned, want[i].abandoned);
    EXPECT_EQ(got[i].fell_below_at, want[i].fell_below_at);
    EXPECT_EQ(got[i].return_when_fell, want[i].return_when_fell);
  }
}

struct Ensemble {
  Task task;
  std::vector<std::unique_ptr<Evaluator>> evaluators;
  std::vector<std::vector<std::uint64_t>> seeds;
  std::vector<EpisodeRequest> requests;

  Ensemble(const std::string& task_name, int policies, int episodes, double spread,
           const std::vector<std::string>& settings = {})
      : task(load_task(task_name, settings)) {
    const Circuit base = with_task_projection(task, load_task_circuit(task),
                                              make_environment(task.environment)->sizes());
    const auto pool = std::make_shared<EnvironmentPool>(environment_factory(task.environment));
    for (int p = 0; p < policies; ++p) {
      evaluators.push_back(std::make_unique<Evaluator>(
          task, varied(base, static_cast<std::uint64_t>(p + 1), spread), pool));
      seeds.push_back(episode_seeds(static_cast<std::uint64_t>(40 + p), episodes));
    }
    for (int p = 0; p < policies; ++p)
      requests.push_back({evaluators[p].get(), seeds[p], RejectionBound{}});
  }
  std::vector<EpisodeResult> alone(std::size_t p, Isa isa) const {
    return evaluators[p]->episodes(seeds[p], isa, 1, requests[p].bound);
  }
};

TEST(EpisodesTogether, EachPolicysEpisodesAreThoseItRunsAlone) {
  Ensemble e("invpend-roboschool", 6, 20, 0.05);  // 120 episodes: all in one batch at once
  // Bounds from the full episodes: some policies are rejected early, others not.
  for (std::size_t p = 0; p < e.requests.size(); ++p) {
    if (p % 3 == 2) continue;  // no bound
    const auto full = e.alone(p, best_isa());
    const double estimate = mean_of_worst(training_returns(full), e.task.objective.filter);
    e.requests[p].bound = {e.task.objective.filter, estimate + (p % 3 == 0 ? 1.0 : -1.0)};
  }
  for (const Isa isa : supported_isas())
    for (const int workers : {1, 2}) {
      const auto together = episodes_together(e.requests, isa, workers);
      ASSERT_EQ(together.size(), e.requests.size());
      int stopped = 0;
      for (std::size_t p = 0; p < e.requests.size(); ++p) {
        // Every episode started at once, as alone: the engine stops at the same steps.
        expect_same(together[p], e.alone(p, isa),
                    std::string(to_string(isa)) + ", " + std::to_string(workers) +
                        " workers, policy " + std::to_string(p));
        for (const auto& r : together[p]) stopped += r.abandoned ? 1 : 0;
      }
      EXPECT_GT(stopped, 0);  // the bounds above the estimate stop episodes in the engine
    }
}

TEST(EpisodesTogether, OneEpisodeEachStopsWhereEachFalls) {
  // Parking: one episode per estimate, whose return only falls.
  Ensemble e("parking", 12, 1, 0.02);
  for (std::size_t p = 0; p < e.requests.size(); ++p) {
    const auto full = e.alone(p, best_isa());
    e.requests[p].bound = {1, full[0].training_return * (p % 2 == 0 ? 0.5 : 1.5), true};
  }
  for (const Isa isa : supported_isas()) {
    const auto together = episodes_together(e.requests, isa, 1);
    int stopped = 0;
    for (std::size_t p = 0; p < e.requests.size(); ++p) {
      expect_same(together[p], e.alone(p, isa),
                  std::string(to_string(isa)) + ", policy " + std::to_string(p));
      stopped += together[p][0].abandoned ? 1 : 0;
    }
    EXPECT_EQ(stopped, 6) << to_string(isa);  // those whose bound is half their return
  }
}

TEST(EpisodesTogether, LargerRequestsAreQueuedAndCutAfterwards) {
  // 200 episodes each: more than a batch's lanes, so they queue and run to their ends.
  Ensemble e("invpend-roboschool", 3, 200, 0.05, {"horizon=100"});
  for (std::size_t p = 0; p < e.requests.size(); ++p) {
    const auto full = e.alone(p, best_isa());
    e.requests[p].bound = {10, mean_of_worst(training_returns(full), 10) + 1.0};
  }
  const auto together = episodes_together(e.requests, best_isa(), 1);
  for (std::size_t p = 0; p < e.requests.size(); ++p) {
    auto got = together[p];
    auto want = e.alone(p, best_isa());
    for (const auto& r : got) EXPECT_FALSE(r.abandoned);
    EXPECT_TRUE(apply_rejection_bound(got, e.requests[p].bound));
    EXPECT_TRUE(apply_rejection_bound(want, e.requests[p].bound));
    expect_same(got, want, "policy " + std::to_string(p));
  }
}

TEST(EpisodesTogether, PoliciesThatCannotShareLanesRunOnTheirOwn) {
  Ensemble e("mountaincar-gym", 3, 20, 0.05);
  const Network mlp = make_network(e.task, parse_network_spec("mlp:4"),
                                   make_environment(e.task.environment)->sizes());
  const Evaluator network{e.task, mlp};
  Task doubles = e.task;
  doubles.solver.precision = Precision::float64;
  const Evaluator in_float64{doubles, load_task_circuit(e.task)};
  const auto seeds = episode_seeds(9, 20);
  auto requests = e.requests;
  requests.push_back({&network, seeds, {}});
  requests.push_back({&in_float64, seeds, {}});
  const auto together = episodes_together(requests, best_isa(), 2);
  for (std::size_t p = 0; p < e.requests.size(); ++p)
    expect_same(together[p], e.alone(p, best_isa()), "circuit " + std::to_string(p));
  expect_same(together[3], network.episodes(seeds), "network");
  expect_same(together[4], in_float64.episodes(seeds), "float64 circuit");
}

}  // namespace
}  // namespace ncp
