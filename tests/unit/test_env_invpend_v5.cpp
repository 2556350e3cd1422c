// Gymnasium InvertedPendulum-v5 on MuJoCo (spec/tasks.md, "Beyond the paper's five tasks").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "env/inverted_pendulum.hpp"
#include "ncp/rollout.hpp"
#include "ncp/task.hpp"

namespace {

using ncp::env::InvertedPendulumV5;

double balance(std::span<const double> o) {
  return 5.0 * o[1] + 1.0 * o[3] + 0.1 * o[0] + 0.1 * o[2];
}

TEST(EnvInvpendV5, ModelMatchesGymnasium) {
  InvertedPendulumV5 env;
  const mjModel& m = env.physics().model();
  EXPECT_DOUBLE_EQ(m.opt.timestep, 0.02);
  EXPECT_EQ(m.opt.integrator, mjINT_RK4);
  EXPECT_DOUBLE_EQ(m.opt.gravity[2], -9.81);
  EXPECT_DOUBLE_EQ(m.dof_damping[0], 1.0);
  EXPECT_DOUBLE_EQ(m.dof_damping[1], 1.0);
  EXPECT_EQ(m.jnt_limited[1], 1);
  EXPECT_NEAR(m.jnt_range[3], std::numbers::pi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(m.actuator_ctrlrange[1], 3.0);
  EXPECT_DOUBLE_EQ(m.actuator_gear[0], 100.0);
}

TEST(EnvInvpendV5, ResetDistribution) {
  InvertedPendulumV5 env;
  std::vector<double> o(4);
  double lo[4] = {1, 1, 1, 1}, hi[4] = {-1, -1, -1, -1};
  for (std::uint64_t seed = 0; seed < 500; ++seed) {
    env.reset(seed, o);
    for (int i = 0; i < 4; ++i) {
      EXPECT_LE(std::abs(o[i]), 0.01);
      lo[i] = std::min(lo[i], o[i]);
      hi[i] = std::max(hi[i], o[i]);
    }
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(lo[i], -0.009);
    EXPECT_GT(hi[i], 0.009);
  }
}

TEST(EnvInvpendV5, ZeroActionFallsAndTheLastStepEarnsNothing) {
  InvertedPendulumV5 env;
  std::vector<double> o(4);
  env.reset(0, o);
  env.physics().set_state(0, 0.01, 0, 0);
  const double zero[1] = {0};
  int steps = 0;
  double previous = 0.01;
  for (;;) {
    const auto r = env.step(zero, o);
    ++steps;
    EXPECT_GT(o[1], previous);
    previous = o[1];
    EXPECT_EQ(r.terminated, std::abs(o[1]) > 0.2);
    EXPECT_EQ(r.reward, r.terminated ? 0.0 : 1.0);
    if (r.terminated) break;
    ASSERT_LT(steps, 1000);
  }
  EXPECT_LT(steps * 0.04, 2.0);  // two 0.02 s physics steps per environment step
}

TEST(EnvInvpendV5, ControlIsClampedToThree) {
  InvertedPendulumV5 a, b;
  std::vector<double> oa(4), ob(4);
  a.reset(3, oa);
  b.reset(3, ob);
  const double three[1] = {3.0}, ten[1] = {10.0};
  a.step(three, oa);
  b.step(ten, ob);
  EXPECT_EQ(oa, ob);
  EXPECT_GT(oa[2], 0.1);
}

TEST(EnvInvpendV5, PdControllerSolves) {
  InvertedPendulumV5 env;
  std::vector<double> o(4);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    env.reset(seed, o);
    double total = 0;
    int steps = 0;
    for (;;) {
      const double a[1] = {balance(o)};
      const auto r = env.step(a, o);
      total += r.reward;
      ++steps;
      ASSERT_FALSE(r.terminated);
      if (r.truncated) break;
    }
    EXPECT_EQ(steps, 1000);
    EXPECT_EQ(total, 1000.0);  // above Gymnasium's 950
  }
}

TEST(EnvInvpendV5, UnstableSimulationTerminates) {
  InvertedPendulumV5 env;
  std::vector<double> o(4);
  env.reset(0, o);
  env.physics().set_state(0, 0, 1e300, 0);  // MuJoCo flags the state as bad
  const double zero[1] = {0};
  EXPECT_TRUE(env.step(zero, o).terminated);
}

TEST(EnvInvpendV5, TaskLoadsAndRuns) {
  const auto task = ncp::load_task("invpend-v5");
  const ncp::Evaluator evaluator(task, ncp::load_task_circuit(task));
  const auto r = evaluator.episode(1);
  EXPECT_GT(r.steps, 0);
  EXPECT_LE(r.steps, 1000);
}

}  // namespace
