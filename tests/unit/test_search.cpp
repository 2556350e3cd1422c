// The random-search agent: Algorithm 1's rules and the objective estimate (the trainer end to
// end: training/test_train.cpp).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/rollout.hpp"
#include "ncp/search.hpp"
#include "test_support.hpp"

namespace ncp {
namespace {

using test::small_task;

TEST(ObjectiveEstimate, MeanOfTheWorstK) {
  const std::vector<double> returns{5, -1, 3, 10, 0};
  EXPECT_DOUBLE_EQ(mean_of_worst(returns, 5), 17.0 / 5);
  EXPECT_DOUBLE_EQ(mean_of_worst(returns, 2), -0.5);
  EXPECT_DOUBLE_EQ(mean_of_worst(returns, 1), -1);
  EXPECT_DOUBLE_EQ(mean_of_worst(returns, 3), 2.0 / 3);
}

// Runs `iterations` iterations of Algorithm 1 and checks every count change against
// search.md's rules; returns how often a stall took a count past its cap to `over_cap`.
int check_count_rules(const Task& task, int iterations) {
  RandomSearchAgent agent(task, load_circuit("tw"), {}, 7, 0);
  const auto& s = agent.state();
  for (int k = 0; k < kScheduledKinds; ++k) EXPECT_EQ(s.counts[k], task.search.schedule[k].start);
  EXPECT_NE(s.theta, load_circuit("tw").parameters());  // symmetry broken
  int accepted = 0, reevaluated = 0, wrapped = 0;
  for (int i = 0; i < iterations; ++i) {
    const auto theta = s.theta;
    const auto counts = s.counts;
    agent.iterate();
    const bool accept = s.theta != theta;
    const bool reevaluate = !accept && s.stall == 0;
    accepted += accept;
    reevaluated += reevaluate;
    for (int k = 0; k < kScheduledKinds; ++k) {
      const auto& sched = task.search.schedule[k];
      const bool past_cap = counts[k] + 1 > sched.cap;
      const int raised = !past_cap             ? counts[k] + 1
                         : sched.over_cap >= 0 ? sched.over_cap
                                               : sched.cap;
      const int expected = accept       ? std::max(counts[k] - 1, sched.floor)
                           : reevaluate ? raised
                                        : counts[k];
      EXPECT_EQ(s.counts[k], expected) << "iteration " << i << " kind " << k;
      wrapped += reevaluate && past_cap && sched.over_cap >= 0;
    }
    EXPECT_LE(s.stall, task.search.stall_limit);
  }
  EXPECT_GT(accepted, 0);
  EXPECT_GT(reevaluated, 0);
  const auto layout = load_circuit("tw").parameter_layout();
  for (std::size_t i = 0; i < layout.size(); ++i)
    EXPECT_TRUE(layout[i].bounds.contains(s.theta[i]));
  EXPECT_EQ(s.iteration, iterations);
  return wrapped;
}

TEST(RandomSearchAgent, FollowsTheCountRules) {
  check_count_rules(small_task(), 40);
}

// The mountain-car script sets the weight count back to 12 when it would pass 16.
TEST(RandomSearchAgent, AWeightCountPastItsCapGoesBackToTwelveOnMountainCar) {
  const Task task = small_task({"search.stall_limit=1", "search.w.start=15"});
  EXPECT_GT(check_count_rules(task, 60), 0);
}

// An environment that pays nothing whatever the circuit does: a pure plateau.
class FlatEnvironment : public test::MountainCarShaped {
 public:
  FlatEnvironment() : MountainCarShaped("flat") {}
  void reset(std::uint64_t, std::span<double> observation) override {
    std::fill(observation.begin(), observation.end(), 0.5);
  }
  StepResult step(std::span<const double>, std::span<double>) override { return {0, false, false}; }
};

// On a plateau (mountain car's do-nothing optimum) "paper" rejects every move; "restarts"
// takes the neutral ones, without touching the counts, so the search can drift off it.
TEST(RandomSearchAgent, RestartsTakesNeutralMovesThePaperRejects) {
  const EnvironmentFactory flat = [] { return std::make_unique<FlatEnvironment>(); };
  for (const auto method : {SearchMethod::paper, SearchMethod::restarts}) {
    const Task task = small_task({"horizon=5", fmt::format("search.method={}", to_string(method)),
                                  "search.stall_limit=1000"});
    RandomSearchAgent agent(task, load_circuit("tw"), flat, 3, 0);
    int moved = 0;
    for (int i = 0; i < 20; ++i) {
      const auto theta = agent.state().theta;
      const auto counts = agent.state().counts;
      agent.iterate();
      EXPECT_EQ(agent.state().objective, 0);
      EXPECT_EQ(agent.state().counts, counts);
      moved += agent.state().theta != theta;
    }
    if (method == SearchMethod::paper) {
      EXPECT_EQ(moved, 0);
    } else {
      EXPECT_GT(moved, 15);  // all but the draws that perturb nothing
    }
  }
}

// An agent keeps its own copy of the task (it used to keep a reference: a dangling one when
// built from a temporary; ASan reports the use after free).
TEST(RandomSearchAgent, OutlivesTheTaskItWasMadeFrom) {
  RandomSearchAgent agent(small_task(), load_circuit("tw"), {}, 7, 0);
  RandomSearchAgent twin(small_task(), load_circuit("tw"), {}, 7, 0);
  for (int i = 0; i < 5; ++i) {
    agent.iterate();
    twin.iterate();
  }
  EXPECT_EQ(agent.state().theta, twin.state().theta);
  EXPECT_EQ(agent.state().iteration, 5);
  EXPECT_TRUE(std::isfinite(agent.evaluate(2, 1)));
}

}  // namespace
}  // namespace ncp
