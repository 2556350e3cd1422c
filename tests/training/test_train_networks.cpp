// Baseline networks under the trainer (issue #18): the original's noise schedule, and the
// trainer's guarantees (threads, resume, saved policy) for every network kind and method.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "ncp/error.hpp"
#include "ncp/rollout.hpp"
#include "ncp/search.hpp"
#include "ncp/trainable.hpp"
#include "short_runs.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

using test::restarting_task;
using test::small_task;

Network network_for(const Task& task, const std::string& spec) {
  return make_network(task, parse_network_spec(spec), make_environment(task.environment)->sizes());
}

TrainOptions three_agents(const std::filesystem::path& out = {}) {
  TrainOptions o;
  o.agents = 3;
  o.iterations = 25;
  o.seed = 5;
  o.out_dir = out;
  return o;
}

void expect_same(const TrainResult& a, const TrainResult& b) {
  ASSERT_EQ(a.agents.size(), b.agents.size());
  for (std::size_t i = 0; i < a.agents.size(); ++i) {
    EXPECT_EQ(a.agents[i].policy.parameters(), b.agents[i].policy.parameters()) << i;
    EXPECT_EQ(a.agents[i].final_mean, b.agents[i].final_mean) << i;
    EXPECT_EQ(a.agents[i].average_over_training, b.agents[i].average_over_training) << i;
    EXPECT_EQ(a.agents[i].environment_steps, b.agents[i].environment_steps) << i;
    EXPECT_EQ(a.agents[i].restarts, b.agents[i].restarts) << i;
  }
}

class TrainNetwork : public testing::TestWithParam<std::tuple<std::string, SearchMethod>> {
 protected:
  static Task task() {
    return std::get<1>(GetParam()) == SearchMethod::paper ? small_task() : restarting_task();
  }
  static Network network() { return network_for(task(), std::get<0>(GetParam())); }
  static TrainResult run(int threads, const TrainOptions& o = three_agents()) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    return train(task(), network(), o);
  }
};
INSTANTIATE_TEST_SUITE_P(Each, TrainNetwork,
                         testing::Combine(testing::Values("mlp:4", "mlp", "lstm:3"),
                                          testing::Values(SearchMethod::paper,
                                                          SearchMethod::restarts)),
                         [](const auto& param_info) {
                           std::string name = std::get<0>(param_info.param);
                           for (char& c : name)
                             if (c == ':') c = '_';
                           return name + "_" +
                                  std::string(to_string(std::get<1>(param_info.param)));
                         });

TEST_P(TrainNetwork, SameSeedSameResultWhateverTheThreads) {
  const auto one = run(1);
  ASSERT_TRUE(one.agents[0].policy.is_network());
  EXPECT_EQ(one.agents[0].policy.network().spec(), network().spec());
  EXPECT_NE(one.agents[0].policy.parameters(), Trainable(network()).parameters());  // trained
  expect_same(one, run(2));
}

TEST_P(TrainNetwork, ResumeAfterAnInterruptionEqualsAnUninterruptedRunAndTheFileIsTheResult) {
  const auto reference = run(2);
  test::TempDir dir;
  std::atomic<bool> stop{false};
  TrainOptions o = three_agents(dir.path());
  o.stop = &stop;
  const auto first = train(task(), network(), o, [&](const Progress& p) {
    if (p.iteration >= 12) stop = true;
  });
  ASSERT_TRUE(first.interrupted);
  o.stop = nullptr;
  o.resume = true;
  const auto finished = run(1, o);
  expect_same(reference, finished);
  const Trainable saved = load_trainable(dir / "agent-02" / "network.json");
  EXPECT_EQ(saved.parameters(), finished.agents[2].policy.parameters());
  EXPECT_EQ(load_trainable(dir / "best.json").parameters(),
            finished.agents[finished.best_agent].policy.parameters());
  // The saved network repeats the agent's final evaluation.
  const auto& agent = finished.agents[2];
  const Evaluator evaluator(task(), saved);
  const auto seeds = episode_seeds(agent.final_seed, task().success.episodes);
  const auto results = evaluator.episodes(seeds);
  EXPECT_EQ(summarize(task().success.on_environment_return ? environment_returns(results)
                                                           : training_returns(results))
                .mean,
            agent.final_mean);
}

// The original's baseline search: every weight gets N(0, noise^2); noise halves on an accepted
// candidate (floor 0.01) and grows 5x after more than stall_limit iterations without one (cap 1).
TEST(TrainNetworkSchedule, NoiseHalvesOnAcceptanceAndGrowsAfterAStall) {
  const Task task = small_task({"search.stall_limit=3"});
  ASSERT_EQ(task.search.method, SearchMethod::paper);
  RandomSearchAgent agent(task, network_for(task, "mlp:4"), {}, 3, 0);
  EXPECT_EQ(agent.state().noise, task.search.network_noise_start);
  int accepted = 0, stalls = 0;
  for (int i = 0; i < 60; ++i) {
    const AgentState before = agent.state();
    agent.iterate();
    const AgentState& after = agent.state();
    // Method "paper": theta moves only when a candidate is accepted (a stall's re-estimate may
    // raise the objective of the same theta).
    if (after.theta != before.theta) {
      ++accepted;
      EXPECT_EQ(after.noise, std::max(before.noise * 0.5, task.search.network_noise_floor)) << i;
    } else if (after.stall == 0) {
      ++stalls;
      EXPECT_EQ(after.noise, std::min(before.noise * 5.0, task.search.network_noise_cap)) << i;
    } else {
      EXPECT_EQ(after.noise, before.noise) << i;
    }
  }
  EXPECT_GT(accepted, 0);
  EXPECT_GT(stalls, 0);
}

TEST(TrainNetworkSchedule, TheNoiseSettingsAreCheckedAndAResumedNoiseToo) {
  EXPECT_THAT(test::error_of([] { small_task({"search.network_noise_start=2"}); }),
              HasSubstr("network_noise_start"));
  const Task task = small_task();
  test::TempDir dir;
  TrainOptions o = three_agents(dir.path());
  o.agents = 1;
  o.iterations = 10;
  train(task, network_for(task, "mlp:2"), o);
  const auto file = dir / "agent-00" / "checkpoint.json";
  auto j = nlohmann::json::parse(std::ifstream(file));
  EXPECT_TRUE(j.contains("noise"));
  // A circuit run's checkpoint has no noise (its files stay as before networks existed).
  test::TempDir circuit_dir;
  TrainOptions c = o;
  c.out_dir = circuit_dir.path();
  train(task, load_task_circuit(task), c);
  EXPECT_FALSE(nlohmann::json::parse(std::ifstream(circuit_dir / "agent-00" / "checkpoint.json"))
                   .contains("noise"));
  // Another network shape cannot resume the run.
  o.resume = true;
  const auto message = test::error_of([&] { train(task, network_for(task, "mlp:3"), o); });
  EXPECT_THAT(message, HasSubstr("policy"));
}

}  // namespace
}  // namespace ncp
