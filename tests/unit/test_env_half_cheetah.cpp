// HalfCheetah-v5 (and its alias HalfCheetah-v2) on MuJoCo (spec/tasks.md, "Beyond the paper's
// five tasks"): the model, the reset, the reward by hand, frame skip 5, long episodes.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <numeric>
#include <vector>

#include "env/half_cheetah.hpp"
#include "env/mujoco_model.hpp"
#include "ncp/environment.hpp"
#include "ncp/random.hpp"

namespace {

using ncp::env::HalfCheetah;
using ncp::env::MujocoCheetah;
using Action = std::array<double, 6>;

constexpr Action kZero{};

std::vector<double> at_rest() {
  return std::vector<double>(MujocoCheetah::kJoints, 0.0);
}

// The return of one episode of `policy(step, random)` from reset `seed`.
template <class Policy>
double episode_return(HalfCheetah& env, std::uint64_t seed, Policy policy) {
  std::vector<double> o(17);
  env.reset(seed, o);
  ncp::Random random(seed + 1000);
  double total = 0;
  for (int s = 0;; ++s) {
    const Action a = policy(s, random);
    const auto r = env.step(a, o);
    total += r.reward;
    EXPECT_FALSE(r.terminated);
    if (r.terminated || r.truncated) break;
  }
  return total;
}

Action uniform_action(ncp::Random& random, double bound) {
  Action a;
  for (double& v : a) v = random.uniform(-bound, bound);
  return a;
}

TEST(EnvHalfCheetah, ModelMatchesGymnasium) {
  HalfCheetah env;
  const mjModel& m = env.physics().model();
  EXPECT_DOUBLE_EQ(m.opt.timestep, 0.01);
  EXPECT_EQ(m.opt.integrator, mjINT_EULER);
  EXPECT_DOUBLE_EQ(m.opt.gravity[2], -9.81);
  EXPECT_DOUBLE_EQ(env.dt(), 0.05);
  ASSERT_EQ(m.nq, 9);
  ASSERT_EQ(m.nu, 6);
  ASSERT_EQ(m.ngeom, 9);  // the floor and 8 capsules
  double mass = 0;
  for (int b = 0; b < m.nbody; ++b) mass += m.body_mass[b];
  EXPECT_NEAR(mass, 14.0, 1e-12);
  const double gears[6] = {120, 90, 60, 120, 60, 30};
  for (int i = 0; i < 6; ++i) {
    EXPECT_DOUBLE_EQ(m.actuator_gear[6 * i], gears[i]);
    EXPECT_EQ(m.actuator_ctrllimited[i], 1);
    EXPECT_DOUBLE_EQ(m.actuator_ctrlrange[2 * i], -1.0);
    EXPECT_DOUBLE_EQ(m.actuator_ctrlrange[2 * i + 1], 1.0);
  }
  // bthigh: damping 6, stiffness 240, armature 0.1 (the default), range [-0.52, 1.05].
  EXPECT_DOUBLE_EQ(m.dof_damping[3], 6.0);
  EXPECT_DOUBLE_EQ(m.jnt_stiffness[3], 240.0);
  EXPECT_DOUBLE_EQ(m.dof_armature[3], 0.1);
  EXPECT_DOUBLE_EQ(m.jnt_range[6], -0.52);
  EXPECT_DOUBLE_EQ(m.jnt_range[7], 1.05);
  EXPECT_DOUBLE_EQ(m.dof_armature[0], 0.0);  // the root joints: no armature, no limits
  EXPECT_EQ(m.jnt_limited[0], 0);
  EXPECT_DOUBLE_EQ(m.geom_friction[3], 0.4);
}

TEST(EnvHalfCheetah, SizesNamesAndObservationLayout) {
  HalfCheetah env;
  EXPECT_EQ(env.observation_size(), 17);
  EXPECT_EQ(env.action_size(), 6);
  EXPECT_EQ(env.time_limit(), 1000);
  EXPECT_EQ(env.name(), "HalfCheetah-v5");
  EXPECT_EQ(ncp::make_environment("HalfCheetah-v2")->name(), "HalfCheetah-v2");
  for (const auto& b : env.action_bounds()) {
    EXPECT_EQ(b.lower, -1.0);
    EXPECT_EQ(b.upper, 1.0);
  }
  std::vector<double> o(17);
  env.reset(5, o);
  const auto qpos = env.physics().qpos(), qvel = env.physics().qvel();
  for (int i = 0; i < 8; ++i) EXPECT_EQ(o[i], qpos[i + 1]) << i;  // rootx is left out
  for (int i = 0; i < 9; ++i) EXPECT_EQ(o[8 + i], qvel[i]) << i;
}

TEST(EnvHalfCheetah, ResetIsDeterministicAndWithinTheNoise) {
  HalfCheetah a, b;
  std::vector<double> oa(17), ob(17);
  a.reset(11, oa);
  b.reset(11, ob);
  EXPECT_EQ(oa, ob);
  b.reset(12, ob);
  EXPECT_NE(oa, ob);
  // qpos = qpos0 (all 0) + U(-0.1, 0.1), qvel = 0.1 N(0, 1), on all 9 of each.
  double lo = 1, hi = -1, sum = 0, squares = 0;
  int n = 0;
  for (std::uint64_t seed = 0; seed < 500; ++seed) {
    a.reset(seed, oa);
    for (double q : a.physics().qpos()) lo = std::min(lo, q), hi = std::max(hi, q);
    for (double v : a.physics().qvel()) sum += v, squares += v * v, ++n;
    EXPECT_EQ(a.physics().time(), 0.0);
  }
  EXPECT_GE(lo, -0.1);
  EXPECT_LT(hi, 0.1);
  EXPECT_LT(lo, -0.099);
  EXPECT_GT(hi, 0.099);
  const double mean = sum / n, deviation = std::sqrt(squares / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.005);
  EXPECT_NEAR(deviation, 0.1, 0.004);
}

TEST(EnvHalfCheetah, ZeroActionRewardIsTheForwardVelocity) {
  HalfCheetah env;
  std::vector<double> o(17);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    env.reset(seed, o);
    for (int s = 0; s < 20; ++s) {
      const double x_before = env.physics().qpos()[0];
      const auto r = env.step(kZero, o);
      const double x_after = env.physics().qpos()[0];
      EXPECT_EQ(r.reward, (x_after - x_before) / 0.05);
      EXPECT_NE(x_after, x_before);  // the reset velocity moves it
    }
  }
}

TEST(EnvHalfCheetah, ControlCostIsOfTheActionAsGivenWhileMujocoClamps) {
  HalfCheetah one, two;
  std::vector<double> o1(17), o2(17);
  one.reset(3, o1);
  two.reset(3, o2);
  Action ones, twos;
  ones.fill(1.0);
  twos.fill(2.0);
  for (int s = 0; s < 30; ++s) {
    const double x_before = two.physics().qpos()[0];
    const auto r1 = one.step(ones, o1);
    const auto r2 = two.step(twos, o2);
    const double forward = (two.physics().qpos()[0] - x_before) / 0.05;
    ASSERT_EQ(o1, o2) << "step " << s;             // ctrl 2 is clamped to 1: the same motion
    EXPECT_NEAR(r2.reward, forward - 2.4, 1e-12);  // 0.1 * 6 * 2^2
    EXPECT_NEAR(r1.reward, forward - 0.6, 1e-12);
  }
  EXPECT_EQ(two.physics().ctrl()[0], 2.0);  // handed to MuJoCo as given
  // An uneven action: 0.1 (0.09 + 0.25 + 0.01 + 0.81 + 0.04 + 0.16) = 0.136.
  const Action uneven{0.3, -0.5, 0.1, 0.9, -0.2, 0.4};
  const double x_before = one.physics().qpos()[0];
  const auto r = one.step(uneven, o1);
  EXPECT_NEAR(r.reward, (one.physics().qpos()[0] - x_before) / 0.05 - 0.136, 1e-12);
}

// One environment step is mj_step five times on a fresh mjData of the same model.
TEST(EnvHalfCheetah, OneStepIsFiveMujocoStepsOfTheModel) {
  HalfCheetah env;
  std::vector<double> o(17);
  env.reset(21, o);
  const auto model = ncp::env::embedded_model(HalfCheetah::kModelPath);
  ASSERT_EQ(model.get(), &env.physics().model());
  const auto data = ncp::env::make_data(*model);
  std::copy_n(env.physics().qpos().data(), 9, data->qpos);
  std::copy_n(env.physics().qvel().data(), 9, data->qvel);
  const Action a{0.5, -1.0, 0.25, 0.8, -0.3, 1.5};
  std::copy(a.begin(), a.end(), data->ctrl);
  mj_forward(model.get(), data.get());
  env.step(a, o);
  for (int i = 0; i < 4; ++i) mj_step(model.get(), data.get());
  EXPECT_NE(data->qpos[0], env.physics().qpos()[0]);  // four are not enough
  mj_step(model.get(), data.get());
  EXPECT_DOUBLE_EQ(data->time, 0.05);
  EXPECT_EQ(env.physics().time(), data->time);
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(env.physics().qpos()[i], data->qpos[i]) << i;
    EXPECT_EQ(env.physics().qvel()[i], data->qvel[i]) << i;
  }
}

// From qpos0 at rest the feet are about 0.07 m above the floor: free fall (semi-implicit
// Euler: v = -g k h, z = -g h^2 (1 + ... + 5) after one step), then it lands and settles.
TEST(EnvHalfCheetah, FallsUnderGravityThenSettlesWithoutEverTerminating) {
  HalfCheetah env;
  std::vector<double> o(17);
  env.reset(0, o);
  env.physics().set_state(at_rest(), at_rest());
  auto r = env.step(kZero, o);
  EXPECT_NEAR(o[9], -9.81 * 0.05, 1e-9);                          // rootz velocity
  EXPECT_NEAR(o[0], -9.81 * 1e-4 * 15, 1e-9);                     // rootz
  EXPECT_NEAR(r.reward, 0.0, 1e-9);                               // no horizontal motion yet
  for (int i = 1; i < 8; ++i) EXPECT_NEAR(o[i], 0.0, 1e-9) << i;  // falls without turning
  int steps = 1;
  while (!r.truncated) {
    ASSERT_FALSE(r.terminated) << "step " << steps;
    r = env.step(kZero, o);
    ++steps;
    ASSERT_LE(steps, 1000);
    ASSERT_EQ(r.truncated, steps == 1000);
  }
  EXPECT_EQ(steps, 1000);
  for (int i = 8; i < 17; ++i) EXPECT_NEAR(o[i], 0.0, 1e-3) << "velocity " << i;  // at rest
  EXPECT_LT(o[0], -0.05);  // lower than it started, standing on the floor
  EXPECT_GT(o[0], -0.7);
}

TEST(EnvHalfCheetah, ZeroActionFromResetsRunsTheFull1000Steps) {
  HalfCheetah env;
  for (std::uint64_t seed = 0; seed < 3; ++seed)
    EXPECT_TRUE(std::isfinite(episode_return(env, seed, [](int, ncp::Random&) { return kZero; })));
}

TEST(EnvHalfCheetah, LargeRandomActionsStayFinite) {
  HalfCheetah env;
  std::vector<double> o(17);
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    env.reset(seed, o);
    ncp::Random random(seed + 77);
    for (int s = 1; s <= 1000; ++s) {
      const Action a = uniform_action(random, 5.0);
      const auto r = env.step(a, o);
      ASSERT_TRUE(std::isfinite(r.reward)) << "step " << s;
      for (double v : o) ASSERT_TRUE(std::isfinite(v)) << "step " << s;
      ASSERT_FALSE(r.terminated) << "step " << s;
      ASSERT_EQ(r.truncated, s == 1000);
      ASSERT_LT(std::abs(o[0]), 2.0);  // rootz: it flips and tumbles but stays near the floor
    }
  }
}

TEST(EnvHalfCheetah, UnstableSimulationTerminates) {
  HalfCheetah env;
  std::vector<double> o(17);
  env.reset(0, o);
  auto qvel = at_rest();
  qvel[4] = 1e300;  // MuJoCo flags the state as bad (and resets it)
  env.physics().set_state(at_rest(), qvel);
  Action a;
  a.fill(0.5);
  const auto r = env.step(a, o);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_NEAR(r.reward, -0.15, 1e-12);  // only the control cost: the motion is meaningless
  for (double v : o) EXPECT_TRUE(std::isfinite(v));
}

// The <size> of the model covers the worst case: 16 contacts (2 for each of the 8 capsules)
// of 4 rows each and all 6 joint limits, 70 constraint rows (njmax="69" fails here).
TEST(EnvHalfCheetah, BuriedInTheFloorFitsTheConstraintBuffers) {
  HalfCheetah env;
  std::vector<double> o(17);
  env.reset(0, o);
  auto qpos = at_rest();
  qpos[1] = -0.9;  // the torso 0.2 m below the floor, the legs deeper
  const mjModel& m = env.physics().model();
  for (int j = 3; j < 9; ++j) qpos[j] = m.jnt_range[2 * j] - 0.05;  // past the lower limit
  env.physics().set_state(qpos, at_rest());
  ncp::Random random(4);
  for (int s = 0; s < 100; ++s) {
    const Action a = uniform_action(random, 1.0);
    EXPECT_NO_THROW(env.step(a, o)) << "step " << s;
  }
}

TEST(EnvHalfCheetah, TheV2AliasGivesTheSameEpisodes) {
  const auto v2 = ncp::make_environment("HalfCheetah-v2");
  const auto v5 = ncp::make_environment("HalfCheetah-v5");
  std::vector<double> o2(17), o5(17);
  v2->reset(8, o2);
  v5->reset(8, o5);
  ncp::Random random(8);
  for (int s = 0; s < 200; ++s) {
    const Action a = uniform_action(random, 1.0);
    const auto r2 = v2->step(a, o2);
    const auto r5 = v5->step(a, o5);
    ASSERT_EQ(o2, o5);
    ASSERT_EQ(r2.reward, r5.reward);
  }
}

// For scale (docs/environments.md): mean return over 10 episodes (seeds 0-9) of zero action
// and of uniform random actions in [-1, 1].
TEST(EnvHalfCheetah, ReturnsOfZeroAndRandomActions) {
  HalfCheetah env;
  double zero = 0, random = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    zero += episode_return(env, seed, [](int, ncp::Random&) { return kZero; }) / 10;
    random +=
        episode_return(env, seed, [](int, ncp::Random& r) { return uniform_action(r, 1); }) / 10;
  }
  std::cout << "HalfCheetah mean return of 10 episodes: zero action " << zero
            << ", uniform random actions " << random << "\n";
  EXPECT_LT(std::abs(zero), 5.0);  // it only drifts from its reset velocity
  // Random actions pay about 0.1 * 6 / 3 = 0.2 per step for control and go nowhere.
  EXPECT_LT(random, -100.0);
  EXPECT_GT(random, -600.0);
}

}  // namespace
