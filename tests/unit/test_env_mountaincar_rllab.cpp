// rllab's mountain car on Box2D 2.4 (spec/tasks.md section 3).
#include <box2d/box2d.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "env/rllab_box2d.hpp"
#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/rollout.hpp"
#include "ncp/task.hpp"

namespace {

using ncp::env::MountainCarRllab;

TEST(EnvMountainCarRllab, CartMassAndStart) {
  MountainCarRllab env;
  std::vector<double> o(2);
  env.reset_with_velocity(0.0, o);
  EXPECT_NEAR(env.cart().GetMass(), 0.4, 1e-6);
  EXPECT_FLOAT_EQ(env.cart().GetPosition().y, 0.05f);
  EXPECT_EQ(o[0], 0.0);
  EXPECT_EQ(o[1], 0.0);
}

TEST(EnvMountainCarRllab, CartAtRestIsPushedOutOfTheTrackAndStaysOnIt) {
  // The one-sided-chain pitfall: a chain built left to right lets the cart fall through.
  MountainCarRllab env;
  std::vector<double> o(2);
  env.reset_with_velocity(0.0, o);
  const double zero[1] = {0};
  for (int i = 0; i < 100; ++i) {
    const auto r = env.step(zero, o);
    EXPECT_FALSE(r.terminated);
    EXPECT_NEAR(r.reward, -1.0 + env.cart().GetPosition().y, 1e-12);
  }
  // Resting at the bottom on its two lower corners (x = +-0.2): the centre half a cart
  // height above the track there, plus Box2D's contact skin.
  EXPECT_NEAR(env.cart().GetPosition().y, MountainCarRllab::track_height(0.2) + 0.1, 0.02);
  EXPECT_NEAR(o[0], 0.0, 0.01);
  EXPECT_NEAR(o[1], 0.0, 0.01);
}

TEST(EnvMountainCarRllab, FreeMotionOscillatesOnTheTrack) {
  MountainCarRllab env;
  std::vector<double> o(2);
  env.reset_with_velocity(1.0, o);
  const double zero[1] = {0};
  double max_x = 0, min_x = 0;
  for (int i = 0; i < 400; ++i) {
    const auto r = env.step(zero, o);
    ASSERT_FALSE(r.terminated) << "step " << i;
    max_x = std::max(max_x, o[0]);
    min_x = std::min(min_x, o[0]);
    // Never below the track (the box's corners may dip by less than its half-height).
    EXPECT_GT(env.cart().GetPosition().y, MountainCarRllab::track_height(o[0]) - 0.01);
  }
  EXPECT_GT(max_x, 0.1);   // rolls up the right slope
  EXPECT_LT(min_x, -0.1);  // and back down and up the left one
  EXPECT_LT(max_x, 0.6);   // without the energy to reach the goal
}

TEST(EnvMountainCarRllab, EnergyPumpingReachesTheGoal) {
  MountainCarRllab env;
  std::vector<double> o(2);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    env.reset(seed, o);
    int steps = 0;
    double total = 0;
    bool done = false;
    while (!done && steps < 500) {
      const double a[1] = {o[1] >= 0 ? 1.0 : -1.0};
      const auto r = env.step(a, o);
      total += r.reward;
      ++steps;
      done = r.terminated;
    }
    ASSERT_TRUE(done) << "seed " << seed;
    EXPECT_GE(o[0], 0.6);
    EXPECT_GT(total, -200.0);
    EXPECT_LT(total, 0.0);
  }
}

TEST(EnvMountainCarRllab, LeavingOnTheLeftEnds) {
  MountainCarRllab env;
  std::vector<double> o(2);
  // Far more kinetic energy than the climb to height 2 at x = -2 needs (collisions with the
  // coarse 0.05 s steps lose much of it).
  env.reset_with_velocity(-8.0, o);
  bool done = false;
  for (int i = 0; i < 500 && !done; ++i) {
    const double a[1] = {-1.0};
    done = env.step(a, o).terminated;
    if (!done) {
      EXPECT_GT(o[0], -2.0);
    }
  }
  EXPECT_TRUE(done);
  EXPECT_LE(o[0], -2.0);
}

TEST(EnvMountainCarRllab, ResetDistribution) {
  MountainCarRllab env;
  std::vector<double> o(2);
  double lo = 2, hi = -2;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    env.reset(seed, o);
    EXPECT_EQ(o[0], 0.0);
    EXPECT_LE(std::abs(o[1]), 1.0);
    lo = std::min(lo, o[1]);
    hi = std::max(hi, o[1]);
  }
  EXPECT_LT(lo, -0.95);
  EXPECT_GT(hi, 0.95);
}

// An environment reset many times (as EnvironmentPool reuses them) steps exactly like a new
// one: every observation and reward bit-equal over many episodes (real Box2D).
TEST(EnvMountainCarRllab, ReusedEnvironmentStepsLikeAFreshOne) {
  MountainCarRllab reused;
  std::vector<double> o_reused(2), o_fresh(2);
  long compared = 0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    MountainCarRllab fresh;
    reused.reset(seed, o_reused);
    fresh.reset(seed, o_fresh);
    ASSERT_EQ(o_reused, o_fresh);
    std::uint64_t state = seed + 1;  // a fixed pseudo-random policy per seed
    for (int step = 0; step < 500; ++step) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      const double pumping = o_fresh[1] >= 0 ? 1.0 : -1.0;
      const double noise = static_cast<double>(state >> 11) / 9007199254740992.0 * 2.0 - 1.0;
      const double a[1] = {seed % 3 == 0 ? noise : seed % 3 == 1 ? pumping : 0.0};
      const auto r_reused = reused.step(a, o_reused);
      const auto r_fresh = fresh.step(a, o_fresh);
      ASSERT_EQ(o_reused, o_fresh) << "seed " << seed << " step " << step;
      ASSERT_EQ(r_reused.reward, r_fresh.reward) << "seed " << seed << " step " << step;
      ASSERT_EQ(r_reused.terminated, r_fresh.terminated);
      ++compared;
      if (r_fresh.terminated) break;
    }
  }
  EXPECT_GT(compared, 5000);
}

// Box2D's step timers are replaced by no-ops (src/env/rllab_box2d.cpp): the world's profile
// reads zero after a step. Fails if the override stops being linked in (slower, not wrong).
TEST(EnvMountainCarRllab, Box2dStepTimersAreOff) {
  ncp::env::Box2dWorld world;
  b2BodyDef def;
  def.type = b2_dynamicBody;
  b2PolygonShape box;
  box.SetAsBox(0.2f, 0.1f);
  world.world().CreateBody(&def)->CreateFixture(&box, 1.0f);
  for (int i = 0; i < 3; ++i) world.step();
  EXPECT_EQ(world.world().GetProfile().step, 0.0f);
  b2Timer timer;
  EXPECT_EQ(timer.GetMilliseconds(), 0.0f);
}

TEST(EnvMountainCarRllab, TaskRunsTheHorizon) {
  const auto task = ncp::load_task("mountaincar-rllab");
  EXPECT_EQ(task.horizon, 500);
  const ncp::Evaluator evaluator(task, ncp::load_task_circuit(task));
  const auto r = evaluator.episode(1);
  EXPECT_LE(r.steps, 500);
  EXPECT_LT(r.environment_return, 0.0);
}

TEST(EnvMountainCarRllab, WorkBonusAddsThePowerOfThePushToEachStep) {
  const double scale = 0.25;
  const std::vector<std::string> shaping{"shaping.kind=work_bonus", "shaping.observation=1",
                                         "shaping.scale=" + std::to_string(scale)};
  const auto task = ncp::load_task("mountaincar-rllab", shaping);
  const ncp::Evaluator evaluator(task, ncp::load_circuit_for_task(task, "trained"));
  // Each step's bonus is scale * push * the velocity that step ends with, which is the
  // velocity the next step's action is computed from.
  std::vector<double> bonus, push, velocity;
  const auto r = evaluator.reference_episode(3, [&](const ncp::StepRecord& s) {
    bonus.push_back(s.training_reward - s.reward);
    push.push_back(s.action[0]);
    velocity.push_back(s.observation[1]);
  });
  ASSERT_GT(r.steps, 10);
  double work = 0;
  for (std::size_t i = 0; i + 1 < bonus.size(); ++i) {
    EXPECT_NEAR(bonus[i], scale * push[i] * velocity[i + 1], 1e-12) << "step " << i + 1;
    work += push[i] * velocity[i + 1];
  }
  EXPECT_GT(work, 1.0);  // the trained circuit pumps: it pushes along the velocity
  EXPECT_NEAR(r.training_return - r.environment_return,
              std::accumulate(bonus.begin(), bonus.end(), 0.0), 1e-9);
  // The batched engine books the same bonus.
  const auto batched = evaluator.episodes(std::vector<std::uint64_t>{3});
  EXPECT_NEAR(batched[0].training_return - batched[0].environment_return,
              r.training_return - r.environment_return, 1e-3);
}

TEST(EnvMountainCarRllab, ShapingIndicesBeyondTheEnvironmentAreErrors) {
  const auto message = [](const std::vector<std::string>& set) {
    const auto task = ncp::load_task("mountaincar-rllab", set);
    try {
      ncp::Evaluator evaluator(task, ncp::load_task_circuit(task));
    } catch (const ncp::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({"shaping.kind=work_bonus", "shaping.observation=2"}),
            "task mountaincar-rllab: shaping.observation is 2, but there are only 2 observations");
  EXPECT_EQ(message({"shaping.kind=work_bonus", "shaping.observation=1", "shaping.action=1"}),
            "task mountaincar-rllab: shaping.action is 1, but there are only 1 action");
  EXPECT_EQ(message({"shaping.kind=centering_bonus", "shaping.observation=3"}),
            "task mountaincar-rllab: shaping.observation is 3, but there are only 2 observations");
}

}  // namespace
