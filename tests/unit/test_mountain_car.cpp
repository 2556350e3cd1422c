// MountainCarContinuous-v0 against the closed form of tasks.md section 2, and the reference
// circuit's measured performance.
#include <gtest/gtest.h>

#include "env/mountain_car.hpp"
#include "ncp/circuit_io.hpp"
#include "ncp/rollout.hpp"
#include "test_support.hpp"

namespace ncp {
namespace {

TEST(MountainCar, ResetDistribution) {
  env::MountainCarContinuous car;
  std::vector<double> obs(2);
  double lo = 1, hi = -1;
  for (std::uint64_t s = 0; s < 2000; ++s) {
    car.reset(s, obs);
    EXPECT_EQ(obs[1], 0.0);
    lo = std::min(lo, obs[0]);
    hi = std::max(hi, obs[0]);
  }
  EXPECT_GE(lo, -0.6);
  EXPECT_LT(hi, -0.4);
  EXPECT_LT(lo, -0.59);
  EXPECT_GT(hi, -0.41);
  std::vector<double> again(2);
  car.reset(7, obs);
  car.reset(7, again);
  EXPECT_EQ(obs, again);
}

TEST(MountainCar, OneStepFollowsTheClosedForm) {
  env::MountainCarContinuous car;
  std::vector<double> obs(2);
  car.reset(1, obs);
  const double x0 = obs[0];
  const double a = 2.0;  // clipped to 1 for the force, unclipped for the cost
  const auto r = car.step(std::vector<double>{a}, obs);
  const double v = 0.0015 * 1.0 - 0.0025 * std::cos(3 * x0);
  EXPECT_DOUBLE_EQ(obs[1], v);
  EXPECT_DOUBLE_EQ(obs[0], x0 + v);
  EXPECT_DOUBLE_EQ(r.reward, -0.1 * 4.0);
  EXPECT_FALSE(r.terminated);
}

TEST(MountainCar, ZeroActionOscillatesAndTruncatesAt999) {
  env::MountainCarContinuous car;
  std::vector<double> obs(2);
  car.reset(3, obs);
  StepResult r;
  int steps = 0;
  double max_x = -2;
  do {
    r = car.step(std::vector<double>{0.0}, obs);
    ++steps;
    max_x = std::max(max_x, obs[0]);
    EXPECT_EQ(r.reward, 0.0);
  } while (!r.terminated && !r.truncated);
  EXPECT_EQ(steps, 999);
  EXPECT_TRUE(r.truncated);
  EXPECT_LT(max_x, 0.0);  // never near the goal without power
}

TEST(MountainCar, LeftWallStopsTheCar) {
  env::MountainCarContinuous car;
  std::vector<double> obs(2);
  car.reset(0, obs);
  car.position = -1.19;
  car.velocity = -0.05;
  car.step(std::vector<double>{-1.0}, obs);
  EXPECT_EQ(obs[0], -1.2);
  EXPECT_EQ(obs[1], 0.0);
}

TEST(MountainCar, EnergyPumpingReachesTheGoalWithBonus) {
  env::MountainCarContinuous car;
  std::vector<double> obs(2);
  car.reset(5, obs);
  double total = 0;
  StepResult r;
  int steps = 0;
  do {
    const double a = obs[1] >= 0 ? 1.0 : -1.0;
    r = car.step(std::vector<double>{a}, obs);
    total += r.reward;
    ++steps;
  } while (!r.terminated && !r.truncated);
  EXPECT_TRUE(r.terminated);
  EXPECT_GE(obs[0], 0.45);
  EXPECT_NEAR(total, 100.0 - 0.1 * steps, 1e-9);
}

TEST(MountainCar, ReferenceCircuitSolvesTheTask) {
  const Task task = load_task("mountaincar-gym");
  const Circuit c = load_circuit(test::reference("mountaincar_gym_tw_optimized.bnn").string());
  const auto results = Evaluator(task, c).episodes(episode_seeds(11, 200));
  for (const auto& r : results) EXPECT_TRUE(r.terminated);
  const auto stats = summarize(training_returns(results));
  EXPECT_GT(stats.mean, 99.0);  // an independent implementation measures 99.29
  EXPECT_LT(stats.mean, 99.5);
}

TEST(MountainCar, SaturatingInputsBreakTheReferenceCircuit) {
  const std::vector<std::string> set{"model.sensory_saturation=true"};
  const Task task = load_task("mountaincar-gym", set);
  const Circuit c = load_circuit(test::reference("mountaincar_gym_tw_optimized.bnn").string());
  const auto stats = summarize(training_returns(Evaluator(task, c).episodes(episode_seeds(3, 40))));
  EXPECT_LT(stats.mean, 0.0);  // an independent implementation measures -1.2
}

}  // namespace
}  // namespace ncp
