// The rover parking simulator and its tasks (spec/tasks.md section 5).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "env/parking.hpp"
#include "ncp/circuit_io.hpp"
#include "ncp/engine.hpp"
#include "ncp/error.hpp"
#include "ncp/policy.hpp"
#include "ncp/rollout.hpp"
#include "ncp/task.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace {

using ncp::env::Parking;
using ncp::env::Rover;

TEST(EnvParking, ReferenceTrajectory) {
  const auto& t = *ncp::env::reference_trajectory();
  ASSERT_EQ(t.size(), 22u);
  EXPECT_EQ(t.front().t, 0.0f);
  EXPECT_EQ(t.back().t, 32.0f);
  EXPECT_FLOAT_EQ(t.back().x, 0.781439f);
  EXPECT_FLOAT_EQ(t.back().y, 0.571493f);
  for (const auto& c : t) EXPECT_TRUE(c.theta.has_value());
}

TEST(EnvParking, TrajectoryErrorsNameTheLine) {
  const auto message = [](const char* text) {
    try {
      ncp::env::parse_trajectory(text, "track.dat");
    } catch (const ncp::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(message("# c\n0 0 0\n1 0 x\n"), HasSubstr("track.dat:3:"));
  EXPECT_THAT(message("0 0\n"), HasSubstr("track.dat:1:"));
  EXPECT_THAT(message("2 0 0\n1 0 0\n"), HasSubstr("track.dat:2: times"));
  EXPECT_THAT(message("# nothing\n"), HasSubstr("no checkpoints"));
  EXPECT_EQ(ncp::env::parse_trajectory("0 1 2\n3 4 5 6\n", "t").size(), 2u);
}

TEST(EnvParking, StandsStillWithoutCommands) {
  Rover rover;
  for (int i = 0; i < 100; ++i) rover.step(0, 0);
  EXPECT_EQ(rover.x, 0.0f);
  EXPECT_EQ(rover.y, 0.0f);
  EXPECT_EQ(rover.theta, 0.0f);
  EXPECT_NEAR(rover.t, 10.0f, 1e-3f);  // 1000 float32 additions of 0.01
}

TEST(EnvParking, LinearCommandIsDelayedAndRateLimited) {
  Rover rover;
  rover.step(1, 0);  // t 0 .. 0.1: the command is due at 0.15
  EXPECT_EQ(rover.v, 0.0f);
  EXPECT_EQ(rover.v_want, 0.0f);
  rover.step(1, 0);  // due during this step; then at most 0.0031 m/s per substep
  EXPECT_FLOAT_EQ(rover.v_want, 0.16f);
  EXPECT_GT(rover.v, 0.0f);
  EXPECT_LE(rover.v, 6 * 0.0031f + 1e-6f);
  for (int i = 0; i < 10; ++i) rover.step(1, 0);
  EXPECT_FLOAT_EQ(rover.v, 0.16f);  // reached without overshoot
  EXPECT_EQ(rover.y, 0.0f);
  EXPECT_GT(rover.x, 0.0f);
  // Stopping: the same delay, then the same ramp down.
  for (int i = 0; i < 10; ++i) rover.step(0, 0);
  EXPECT_EQ(rover.v, 0.0f);
}

TEST(EnvParking, AngularCommandAndHeadingWrap) {
  Rover rover;
  rover.step(0, 1);  // due at 0.1, reached within a substep of the first step's end
  rover.step(0, 1);
  EXPECT_FLOAT_EQ(rover.w_want, 0.18f);
  EXPECT_GT(rover.w, 0.0f);
  bool wrapped = false;
  float previous = 0;
  for (int i = 0; i < 120; ++i) {
    rover.step(0, 1);
    EXPECT_LE(std::abs(rover.theta), std::numbers::pi_v<float> / 2);
    if (rover.theta < previous) wrapped = true;
    previous = rover.theta;
  }
  EXPECT_FLOAT_EQ(rover.w, 0.18f);
  EXPECT_TRUE(wrapped);  // 0.18 rad/s passes pi/2 after about 9 s
  EXPECT_EQ(rover.x, 0.0f);
}

TEST(EnvParking, ActionsAreClamped) {
  Rover a, b;
  for (int i = 0; i < 30; ++i) {
    a.step(1, -1);
    b.step(7, -9);
  }
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.theta, b.theta);
  EXPECT_FLOAT_EQ(a.w, -0.18f);
}

// The observation after step 30 (3.0 s) carries the signal, so the 31st action sees it first;
// this reading reproduces the independently measured -8.3395 of the reference circuit.
TEST(EnvParking, StartSignalSeenByThe31stAction) {
  Parking env;
  std::vector<double> o(4);
  env.reset(0, o);
  EXPECT_EQ(o[3], 0.0);
  const double zero[2] = {0, 0};
  for (int step = 1; step <= 40; ++step) {
    env.step(zero, o);
    EXPECT_EQ(o[3], step >= 30 ? 1.0 : 0.0) << "after step " << step;
  }
}

TEST(EnvParking, RewardAtEachCheckpointAndDoneAfterTheLast) {
  // Standing still at the origin, each checkpoint costs its squared distance from it.
  Parking env;
  std::vector<double> o(4);
  env.reset(0, o);
  const double zero[2] = {0, 0};
  double expected = 0;
  for (const auto& c : *ncp::env::reference_trajectory())
    expected -= double(c.x * c.x + c.y * c.y + *c.theta * *c.theta);
  double total = 0;
  int steps = 0, rewarded = 0;
  for (;;) {
    const auto r = env.step(zero, o);
    ++steps;
    total += r.reward;
    rewarded += r.reward != 0;
    EXPECT_FALSE(r.truncated);
    if (r.terminated) break;
    ASSERT_LT(steps, 1000);
  }
  EXPECT_EQ(steps, 320);
  EXPECT_NEAR(total, expected, 1e-5);
  EXPECT_EQ(rewarded, 22 - 4);  // the first four checkpoints are at the origin
}

TEST(EnvParking, OnlyTheNextCheckpointIsScored) {
  // Two checkpoints due at once: the second is scored on the next step.
  Parking env(std::make_shared<const ncp::env::Trajectory>(
      ncp::env::parse_trajectory("0.05 1 0\n0.05 0 2\n", "two.dat")));
  std::vector<double> o(4);
  env.reset(0, o);
  const double zero[2] = {0, 0};
  auto r = env.step(zero, o);
  EXPECT_FLOAT_EQ(float(r.reward), -1.0f);
  EXPECT_FALSE(r.terminated);
  r = env.step(zero, o);
  EXPECT_FLOAT_EQ(float(r.reward), -4.0f);
  EXPECT_TRUE(r.terminated);
}

TEST(EnvParking, ReferenceCircuitReproducesThePublishedReturn) {
  const auto task = ncp::load_task("parking");
  const auto circuit = ncp::load_circuit(ncp::test::reference("parking_tw_13neurons.bnn").string());
  // Step by hand to see the final state; the Evaluator must agree.
  Parking env;
  ncp::Policy policy(circuit, ncp::make_interface(task, circuit, env.sizes()), task.solver);
  std::vector<double> o(4), a(2);
  env.reset(0, o);
  policy.step(o, a);  // the warm-up step
  double total = 0;
  int steps = 0;
  for (;;) {
    policy.step(o, a);
    const auto r = env.step(a, o);
    total += r.reward;
    ++steps;
    if (r.terminated) break;
    ASSERT_LT(steps, 320);
  }
  EXPECT_EQ(steps, 320);
  EXPECT_NEAR(total, -8.3395, 0.001);
  EXPECT_NEAR(env.rover().x, 0.806, 0.005);
  EXPECT_NEAR(env.rover().y, 0.167, 0.005);
  EXPECT_NEAR(env.rover().theta, 0.805, 0.005);

  // The engine: to rounding in float64, within the accuracy contract (1e-3) in float32.
  for (const auto& [precision, tolerance] :
       {std::pair{ncp::Precision::float64, 1e-12}, std::pair{ncp::Precision::float32, 1e-3}}) {
    ncp::Task at = task;
    at.solver.precision = precision;
    const auto result = ncp::Evaluator(at, circuit).episode(1);
    EXPECT_EQ(result.steps, 320);
    EXPECT_NEAR(result.training_return, total, tolerance) << ncp::to_string(precision);
  }
}

TEST(EnvParking, BuiltInCircuitsHaveTheExtraMotorNeurons) {
  const auto parking = ncp::load_circuit("parking");
  const auto reference =
      ncp::load_circuit(ncp::test::reference("parking_tw_13neurons.bnn").string());
  ASSERT_EQ(parking.size(), 13);
  ASSERT_EQ(parking.size(), reference.size());
  for (int i = 0; i < parking.size(); ++i) {
    EXPECT_EQ(parking.neurons()[i].name, reference.neurons()[i].name);
    EXPECT_EQ(parking.neurons()[i].role, reference.neurons()[i].role);
  }
  ASSERT_EQ(parking.synapses().size(), reference.synapses().size());
  for (std::size_t i = 0; i < parking.synapses().size(); ++i) {
    EXPECT_EQ(parking.synapses()[i].source, reference.synapses()[i].source);
    EXPECT_EQ(parking.synapses()[i].target, reference.synapses()[i].target);
    EXPECT_EQ(parking.synapses()[i].kind, reference.synapses()[i].kind);
  }
  const auto four = ncp::load_circuit("parking-4dof");
  EXPECT_EQ(four.size(), 13);
  EXPECT_EQ(four.neurons_with_role(ncp::Role::motor).size(), 4u);
  const int avb = four.find_or_throw("AVB"), ava = four.find_or_throw("AVA");
  const auto drives = [&](int from, const char* to) {
    for (const auto& s : four.synapses())
      if (s.source == from && s.target == four.find_or_throw(to)) return true;
    return false;
  };
  EXPECT_TRUE(drives(avb, "FWD"));
  EXPECT_TRUE(drives(avb, "LFT"));
  EXPECT_TRUE(drives(ava, "REV"));
  EXPECT_TRUE(drives(ava, "RGT"));
}

TEST(EnvParking, BothTasksRunOneDeterministicEpisode) {
  for (const char* name : {"parking", "parking-4dof"}) {
    const auto task = ncp::load_task(name);
    const ncp::Evaluator evaluator(task, ncp::load_task_circuit(task));
    const auto a = evaluator.episode(1), b = evaluator.episode(2);
    EXPECT_EQ(a.steps, 320) << name;
    EXPECT_EQ(a.training_return, b.training_return) << name;  // the seed does not matter
    EXPECT_LT(a.training_return, 0.0) << name;
  }
}

}  // namespace
