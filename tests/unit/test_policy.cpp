// A policy owns the task's warm-up step: its first step after reset runs one discarded step
// on the same observation, so that stepping by hand gives the evaluator's episodes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/engine.hpp"
#include "ncp/environment.hpp"
#include "ncp/policy.hpp"
#include "ncp/task.hpp"
#include "test_support.hpp"

namespace ncp {
namespace {

std::vector<std::vector<double>> observations() {
  std::vector<std::vector<double>> rows;
  for (int t = 0; t < 20; ++t) rows.push_back({-0.5 + 0.02 * t, 0.003 * (t % 5) - 0.006});
  return rows;
}

// What every caller had to write before: one extra step, its action discarded.
std::vector<double> by_hand(Policy& plain, const std::vector<std::vector<double>>& rows) {
  std::vector<double> action(1), actions;
  plain.step(rows.front(), action);
  for (const auto& obs : rows) {
    plain.step(obs, action);
    actions.push_back(action[0]);
  }
  return actions;
}

template <class P>
std::vector<double> stepped(P& policy, const std::vector<std::vector<double>>& rows) {
  std::vector<double> action(1), actions;
  for (const auto& obs : rows) {
    policy.step(obs, action);
    actions.push_back(action[0]);
  }
  return actions;
}

TEST(Policy, TheFirstStepAfterResetRunsTheWarmupStep) {
  const Task task = load_task("mountaincar-gym");
  ASSERT_TRUE(task.warmup_step);
  const Circuit c = load_circuit("tw");
  const auto interface = make_interface(task, c, make_environment(task.environment)->sizes());
  const auto rows = observations();
  Policy plain(c, interface, task.solver);
  const auto expected = by_hand(plain, rows);
  Policy warm(c, interface, task.solver, /*warmup_step=*/true);
  EXPECT_TRUE(warm.warmup_step());
  EXPECT_EQ(stepped(warm, rows), expected);
  warm.reset();  // a new episode warms up again
  EXPECT_EQ(stepped(warm, rows), expected);
  // Without the flag the first step is an ordinary one.
  Policy cold(c, interface, task.solver);
  EXPECT_NE(stepped(cold, rows), expected);

  // The engine agrees to rounding in float64, to float32's accuracy in float32.
  for (const auto& [precision, tolerance] :
       {std::pair{Precision::float64, 1e-9}, std::pair{Precision::float32, 1e-5}}) {
    SolverOptions options = task.solver;
    options.precision = precision;
    RealtimePolicy fast(CompiledCircuit(c, interface.clamped_neurons(), options), interface,
                        best_isa(), /*warmup_step=*/true);
    const auto fast_actions = stepped(fast, rows);
    fast.reset();
    EXPECT_EQ(stepped(fast, rows), fast_actions);
    ASSERT_EQ(fast_actions.size(), expected.size());
    for (std::size_t t = 0; t < expected.size(); ++t)
      EXPECT_NEAR(fast_actions[t], expected[t], tolerance) << "step " << t;
  }
}

// A program without an environment gives the sizes itself and gets the task's policy: its
// mapping, solver options and warm-up rule.
TEST(Policy, ATaskMakesItsPolicyFromTheVectorSizesAlone) {
  const Task task = load_task("mountaincar-gym");
  const Circuit c = load_circuit("tw");
  Policy made = make_policy(task, c, {.observation = 2, .action = 1});
  EXPECT_EQ(made.warmup_step(), task.warmup_step);
  EXPECT_EQ(made.interface().observation_size(), 2);
  EXPECT_EQ(made.interface().clamped_neurons(),
            make_interface(task, c, make_environment(task.environment)->sizes()).clamped_neurons());
  Policy plain(c, make_interface(task, c, {2, 1}), task.solver);
  EXPECT_EQ(stepped(made, observations()), by_hand(plain, observations()));
  // Sizes that do not fit the task's channels are refused, naming the task.
  EXPECT_THAT(test::error_of([&] { make_policy(task, c, {.observation = 1, .action = 1}); }),
              testing::HasSubstr("task mountaincar-gym: sensory channel"));
}

}  // namespace
}  // namespace ncp
