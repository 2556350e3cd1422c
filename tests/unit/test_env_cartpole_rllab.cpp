// rllab's cart-pole balancing on Box2D 2.4 (spec/tasks.md section 4).
#include <box2d/box2d.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "env/rllab_box2d.hpp"
#include "ncp/rollout.hpp"
#include "ncp/task.hpp"

namespace {

using ncp::env::CartPoleRllab;

// theta > 0 tips the pole towards -x, so the cart is pushed towards -x to catch it; the weak
// position terms keep the cart near the middle.
double balance(std::span<const double> o) {
  return -10.0 * o[2] - 1.0 * o[3] + 0.05 * o[0] + 0.05 * o[1];
}

TEST(EnvCartPoleRllab, BodiesMatchTheSpec) {
  CartPoleRllab env;
  std::vector<double> o(4);
  env.reset_to(0, 0, 0, 0, o);
  EXPECT_NEAR(env.cart().GetMass(), 1.0, 1e-4);
  EXPECT_NEAR(env.pole().GetMass(), 0.1, 1e-6);
  EXPECT_NEAR(env.pole().GetWorldCenter().y, 0.86603 + 0.5, 1e-5);
  EXPECT_NEAR(env.pole().GetPosition().y, 0.86603, 1e-5);
}

TEST(EnvCartPoleRllab, PoleFallsCounterClockwiseWithoutForce) {
  CartPoleRllab env;
  std::vector<double> o(4);
  env.reset_to(0, 0, 0.01, 0, o);
  const double zero[1] = {0};
  int steps = 0;
  double previous = 0.01;
  for (;;) {
    const auto r = env.step(zero, o);
    ++steps;
    EXPECT_GT(o[2], previous);
    previous = o[2];
    const bool done = std::abs(o[0]) > 2.4 || std::abs(o[2]) > 0.2;
    EXPECT_EQ(r.terminated, done);
    if (done) {
      EXPECT_EQ(r.reward, 0.0);
      break;
    }
    EXPECT_NEAR(r.reward, 10.0 - (1.0 - std::cos(o[2])), 1e-9);
    ASSERT_LT(steps, 500);
  }
  EXPECT_GT(o[0], 0.0);  // the cart recoils to +x as the pole falls to -x
  EXPECT_LT(steps, 60);
}

TEST(EnvCartPoleRllab, ForceIsTenNewtonsPerUnitAndClamped) {
  CartPoleRllab a, b;
  std::vector<double> oa(4), ob(4);
  a.reset_to(0, 0, 0, 0, oa);
  b.reset_to(0, 0, 0, 0, ob);
  const double one[1] = {1.0}, five[1] = {5.0};
  const auto ra = a.step(one, oa);
  b.step(five, ob);
  EXPECT_EQ(oa, ob);
  EXPECT_NEAR(ra.reward, 10.0 - (1.0 - std::cos(oa[2])) - 1e-5 * 100.0, 1e-9);
  // 10 N on 1.1 kg for 0.05 s: about 0.45 m/s (less, as the pole is left behind at first).
  EXPECT_GT(oa[1], 0.3);
  EXPECT_LT(oa[1], 0.5);
}

TEST(EnvCartPoleRllab, CartLeavingTheTrackEnds) {
  CartPoleRllab env;
  std::vector<double> o(4);
  env.reset_to(0, 0, 0, 0, o);
  // Balance around x = 3: the cart crosses 2.4 with the pole up.
  for (int i = 0; i < 500; ++i) {
    std::vector<double> shifted = o;
    shifted[0] -= 3.0;
    const double a[1] = {balance(shifted)};
    const auto r = env.step(a, o);
    ASSERT_LT(std::abs(o[2]), 0.2);
    EXPECT_EQ(r.terminated, o[0] > 2.4);
    if (r.terminated) {
      EXPECT_EQ(r.reward, 0.0);
      return;
    }
  }
  FAIL() << "the cart never left the track";
}

TEST(EnvCartPoleRllab, PdControllerBalancesForTheHorizon) {
  CartPoleRllab env;
  std::vector<double> o(4);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    env.reset(seed, o);
    double total = 0;
    for (int i = 0; i < 500; ++i) {
      const double a[1] = {balance(o)};
      const auto r = env.step(a, o);
      ASSERT_FALSE(r.terminated) << "seed " << seed << " step " << i;
      total += r.reward;
    }
    EXPECT_GT(total, 4990.0);
    EXPECT_LT(total, 5000.0);
  }
}

TEST(EnvCartPoleRllab, ResetDistribution) {
  CartPoleRllab env;
  std::vector<double> o(4);
  const double bound[4] = {0.12, 0.2, 0.01, 0.2};
  double lo[4] = {1, 1, 1, 1}, hi[4] = {-1, -1, -1, -1};
  for (std::uint64_t seed = 0; seed < 500; ++seed) {
    env.reset(seed, o);
    for (int i = 0; i < 4; ++i) {
      EXPECT_LE(std::abs(o[i]), bound[i] * (1 + 1e-6)) << i;
      lo[i] = std::min(lo[i], o[i] / bound[i]);
      hi[i] = std::max(hi[i], o[i] / bound[i]);
    }
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(lo[i], -0.95);
    EXPECT_GT(hi[i], 0.95);
  }
}

TEST(EnvCartPoleRllab, TaskRunsWithinTheHorizon) {
  const auto task = ncp::load_task("cartpole-rllab");
  EXPECT_EQ(task.horizon, 500);
  const ncp::Evaluator evaluator(task, ncp::load_task_circuit(task));
  const auto r = evaluator.episode(1);
  EXPECT_GT(r.steps, 0);
  EXPECT_LE(r.steps, 500);
}

}  // namespace
