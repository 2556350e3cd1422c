// RoboschoolInvertedPendulum-v1 on MuJoCo (spec/tasks.md section 1).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "env/inverted_pendulum.hpp"
#include "env/mujoco_model.hpp"
#include "ncp/circuit_io.hpp"
#include "ncp/environment.hpp"
#include "ncp/error.hpp"
#include "ncp/rollout.hpp"
#include "ncp/task.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace {

using ncp::env::RoboschoolInvertedPendulum;

// A PD controller on the pole angle with weak centring on the cart.
double balance(std::span<const double> o) {
  const double theta = std::asin(o[3]);
  return 5.0 * theta + 1.0 * o[4] + 0.1 * o[0] + 0.1 * o[1];
}

TEST(EnvInvpendRoboschool, ModelMatchesTheSpec) {
  RoboschoolInvertedPendulum env;
  const mjModel& m = env.physics().model();
  EXPECT_DOUBLE_EQ(m.opt.timestep, 0.0165);
  EXPECT_EQ(m.opt.integrator, mjINT_EULER);
  EXPECT_DOUBLE_EQ(m.opt.gravity[2], -9.8);
  ASSERT_EQ(m.nbody, 3);
  EXPECT_NEAR(m.body_mass[1], 10.472, 1e-3);  // cart
  EXPECT_NEAR(m.body_mass[2], 5.0186, 1e-3);  // pole
  EXPECT_EQ(m.nu, 1);
  EXPECT_DOUBLE_EQ(m.actuator_gear[0], 100.0);
  EXPECT_EQ(m.actuator_ctrllimited[0], 1);
  EXPECT_DOUBLE_EQ(m.jnt_range[0], -1.0);
  EXPECT_DOUBLE_EQ(m.jnt_range[1], 1.0);
  EXPECT_EQ(m.jnt_limited[1], 0);
  for (int g = 0; g < m.ngeom; ++g) EXPECT_EQ(m.geom_contype[g] | m.geom_conaffinity[g], 0);
}

TEST(EnvInvpendRoboschool, PoleFallsWithinASecondWithoutForce) {
  RoboschoolInvertedPendulum env;
  std::vector<double> o(5);
  env.reset(0, o);
  env.physics().set_state(0, 0.01, 0, 0);
  const double zero[1] = {0};
  double previous = 0.01;
  int steps = 0;
  for (;;) {
    const auto r = env.step(zero, o);
    ++steps;
    EXPECT_EQ(r.reward, 1.0);  // also on the terminating step
    const double theta = std::asin(o[3]);
    EXPECT_GT(theta, previous);  // tipping towards +x, faster and faster
    previous = theta;
    EXPECT_EQ(r.terminated, std::abs(theta) > 0.2);
    if (r.terminated) break;
    ASSERT_LT(steps, 1000);
  }
  EXPECT_LT(steps * 0.0165, 1.0);
  EXPECT_GT(steps, 10);
}

TEST(EnvInvpendRoboschool, ForceMovesTheCartAlongX) {
  RoboschoolInvertedPendulum env;
  std::vector<double> o(5);
  env.reset(0, o);
  env.physics().set_state(0, 0, 0, 0);
  const double push[1] = {5.0};  // clamped to 1: 100 N on 15.5 kg
  env.step(push, o);
  EXPECT_GT(o[1], 0);
  // The cart starts moving at most as fast as 100 N accelerates the whole system's mass.
  EXPECT_LT(o[1], 100.0 / 10.0 * 0.0165 * 1.01);
  EXPECT_LT(o[4], 0);  // the pole lags behind: tips towards -x
}

TEST(EnvInvpendRoboschool, ResetDistribution) {
  RoboschoolInvertedPendulum env;
  std::vector<double> o(5);
  double lo = 1, hi = -1;
  for (std::uint64_t seed = 0; seed < 500; ++seed) {
    env.reset(seed, o);
    EXPECT_EQ(o[0], 0);
    EXPECT_EQ(o[1], 0);
    EXPECT_EQ(o[4], 0);
    EXPECT_NEAR(o[2] * o[2] + o[3] * o[3], 1.0, 1e-12);
    const double theta = std::atan2(o[3], o[2]);
    EXPECT_LE(std::abs(theta), 0.1);
    lo = std::min(lo, theta);
    hi = std::max(hi, theta);
  }
  EXPECT_LT(lo, -0.095);
  EXPECT_GT(hi, 0.095);
}

TEST(EnvInvpendRoboschool, PdControllerBalancesUntilTheTimeLimit) {
  RoboschoolInvertedPendulum env;
  std::vector<double> o(5);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    env.reset(seed, o);
    int steps = 0;
    double total = 0;
    for (;;) {
      const double a[1] = {balance(o)};
      const auto r = env.step(a, o);
      ++steps;
      total += r.reward;
      ASSERT_FALSE(r.terminated) << "seed " << seed << " step " << steps;
      if (r.truncated) break;
    }
    EXPECT_EQ(steps, 1000);
    EXPECT_EQ(total, 1000.0);
    EXPECT_LT(std::abs(o[0]), 0.5);
  }
}

TEST(EnvInvpendRoboschool, SameSeedSameEpisodeAcrossInstances) {
  RoboschoolInvertedPendulum a, b;
  std::vector<double> oa(5), ob(5);
  a.reset(42, oa);
  b.reset(7, ob);
  b.reset(42, ob);  // a second instance, interleaved: nothing is shared
  for (int i = 0; i < 200; ++i) {
    const double act[1] = {0.3 * std::sin(0.1 * i)};
    const auto ra = a.step(act, oa);
    const auto rb = b.step(act, ob);
    ASSERT_EQ(oa, ob);
    ASSERT_EQ(ra.terminated, rb.terminated);
    if (ra.terminated) break;
  }
}

TEST(EnvInvpendRoboschool, MalformedOrMissingModelNamesThePath) {
  try {
    ncp::env::compile_mjcf("<mujoco><worldbody><body>", "models/broken.xml");
    FAIL() << "no error";
  } catch (const ncp::Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("models/broken.xml")) << e.what();
  }
  try {
    ncp::env::embedded_model("models/no-such-model.xml");
    FAIL() << "no error";
  } catch (const ncp::Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("models/no-such-model.xml")) << e.what();
  }
}

// An error inside MuJoCo (here its stack overflows) comes back as ncp::Error from mujoco_call,
// out of MuJoCo's C frames, and the data can be reset and stepped again.
TEST(EnvInvpendRoboschool, MujocoErrorsBecomeNcpErrors) {
  try {
    ncp::env::mujoco_call([] { mju_error("deliberate"); });
    FAIL() << "no error";
  } catch (const ncp::Error& e) {
    EXPECT_STREQ(e.what(), "MuJoCo error: deliberate");
  }
  const auto model = ncp::env::compile_mjcf(
      "<mujoco><worldbody><body><freejoint/><geom size=\"0.1\"/></body></worldbody></mujoco>",
      "ball.xml");
  auto data = ncp::env::make_data(*model);
  try {
    ncp::env::mujoco_call([&] { mj_stackAlloc(data.get(), 1 << 30); });
    FAIL() << "no error";
  } catch (const ncp::Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("MuJoCo error: Stack overflow")) << e.what();
  }
  ncp::env::mujoco_call([&] {
    mj_resetData(model.get(), data.get());
    mj_step(model.get(), data.get());
  });
  EXPECT_LT(data->qpos[2], 0.0);  // the ball falls
  // A call nested in another restores the outer one's trap.
  EXPECT_THROW(ncp::env::mujoco_call([] {
                 ncp::env::mujoco_call([] {});
                 mju_error("outer");
               }),
               ncp::Error);
}

TEST(EnvInvpendRoboschool, ReferenceCircuitBalancesEveryEpisode) {
  const auto task = ncp::load_task("invpend-roboschool");
  const auto circuit =
      ncp::load_circuit(ncp::test::reference("invpend_roboschool_tw_optimized.bnn").string());
  const ncp::Evaluator evaluator(task, circuit);
  const auto results = evaluator.episodes(ncp::episode_seeds(1, 50));
  for (const auto& r : results) {
    EXPECT_EQ(r.steps, 1000);
    EXPECT_EQ(r.environment_return, 1000.0);
    EXPECT_FALSE(r.terminated);
  }
  const auto shaped = ncp::summarize(ncp::training_returns(results));
  EXPECT_GE(shaped.mean, 1180.0);
  EXPECT_LE(shaped.max, 1200.0);
}

TEST(EnvInvpendRoboschool, UntrainedCircuitDoesNotBalance) {
  const auto task = ncp::load_task("invpend-roboschool");
  const ncp::Evaluator evaluator(task, ncp::load_task_circuit(task));
  const auto results = evaluator.episodes(ncp::episode_seeds(1, 10));
  for (const auto& r : results) EXPECT_TRUE(r.terminated);
}

}  // namespace
