// The report module: the analysis behind the figures, by hand (`ncp plot` and `ncp reproduce`
// end to end: cli/test_cli_report.cpp).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/report.hpp"
#include "ncp/task.hpp"
#include "report/drawing.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

namespace fs = std::filesystem;

report::Trace two_neuron_trace() {
  report::Trace t;
  t.observation_size = 1;
  t.action_size = 1;
  t.neuron_names = {"B", "A"};  // columns in another order than the circuit's
  for (int s = 0; s < 3; ++s) {
    t.steps.push_back(s + 1);
    t.observations.push_back({0.1 * s});
    t.actions.push_back({-0.1 * s});
    t.rewards.push_back(1);
    t.training_rewards.push_back(1);
  }
  t.potentials = {{-40, -70}, {-20, -80}, {-30, -50}};
  return t;
}

Circuit two_neurons() {
  Circuit c;
  c.add_neuron({"A", Role::sensory, 0.5, 1.0, -70.0, {}});
  c.add_neuron({"B", Role::motor, 0.2, 2.0, -40.0, {}});
  c.add_synapse({0, 1, SynapseKind::excitatory, 1.5, 0.2});
  c.add_synapse({0, 1, SynapseKind::gap_junction, 0.5, 0.1});
  return c;
}

TEST(Report, NormalisesLikeThePaper) {
  const auto v = report::normalised_potentials(two_neuron_trace(), two_neurons());
  ASSERT_EQ(v.size(), 3u);
  // A: V_leak -70, min -80, max -50.
  EXPECT_DOUBLE_EQ(v[0][0], 0.0);
  EXPECT_DOUBLE_EQ(v[1][0], -1.0);
  EXPECT_DOUBLE_EQ(v[2][0], 1.0);
  // B: V_leak -40 is its minimum: that side stays 0; max -20 -> 1, -30 -> 0.5.
  EXPECT_DOUBLE_EQ(v[0][1], 0.0);
  EXPECT_DOUBLE_EQ(v[1][1], 1.0);
  EXPECT_DOUBLE_EQ(v[2][1], 0.5);
}

TEST(Report, TimeConstantsByHand) {
  const auto trace = two_neuron_trace();
  const auto c = two_neurons();
  const auto both = report::time_constants(trace, c, GapJunctionMode::bidirectional);
  const auto g = [](double pre) { return 1.5 / (1 + std::exp(-0.2 * (pre + 40))); };
  // B receives the chemical synapse (from A at -70, -80, -50) and the junction.
  const double b_max = 2.0 + g(-50) + 0.5, b_min = 2.0 + g(-80) + 0.5;
  EXPECT_NEAR(both[1].conductance_max, b_max, 1e-12);
  EXPECT_NEAR(both[1].conductance_min, b_min, 1e-12);
  EXPECT_NEAR(both[1].tau_min, 0.2 / b_max, 1e-12);
  EXPECT_NEAR(both[1].tau_max, 0.2 / b_min, 1e-12);
  // A: its leak plus the junction in the bidirectional reading, only the leak one-sided.
  EXPECT_NEAR(both[0].tau_min, 0.5 / 1.5, 1e-12);
  const auto one_sided = report::time_constants(trace, c, GapJunctionMode::one_sided);
  EXPECT_NEAR(one_sided[0].tau_max, 0.5 / 1.0, 1e-12);
}

TEST(Report, TraceRoundTripAndErrors) {
  test::TempDir dir;
  const auto t = two_neuron_trace();
  report::write_trace(t, dir / "t.csv");
  const auto back = report::read_trace(dir / "t.csv");
  EXPECT_EQ(back.neuron_names, t.neuron_names);
  EXPECT_EQ(back.potentials, t.potentials);
  EXPECT_EQ(back.observations, t.observations);
  test::write_file(dir / "bad.csv", "step,obs0,action0,reward,training_reward,A\n1,2,3,4\n");
  try {
    report::read_trace(dir / "bad.csv");
    FAIL() << "a short row was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("bad.csv:2")) << e.what();
  }
  test::write_file(dir / "other.csv", "iteration,objective\n1,2\n");
  EXPECT_THROW(report::read_trace(dir / "other.csv"), Error);
  Circuit other = two_neurons();
  other.rename_neuron(0, "C");
  EXPECT_THROW(report::normalised_potentials(t, other), Error);
}

TEST(Report, Base64) {
  EXPECT_EQ(report::base64(""), "");
  EXPECT_EQ(report::base64("f"), "Zg==");
  EXPECT_EQ(report::base64("fo"), "Zm8=");
  EXPECT_EQ(report::base64("foo"), "Zm9v");
  EXPECT_EQ(report::base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(report::base64(std::string("\xff\x00\x10", 3)), "/wAQ");
}

TEST(Report, MissingGnuplotNamesThePackage) {
  report::Tools none;
  try {
    none.require_gnuplot();
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("gnuplot-nox"));
  }
  test::TempDir dir;
  EXPECT_THROW(report::plot_wiring(none, load_circuit("tw"), dir / "wiring"), Error);
  EXPECT_TRUE(fs::exists(dir / "wiring.csv")) << "the data is written even without gnuplot";
}

}  // namespace
}  // namespace ncp

namespace ncp {
namespace {

// Legends name each observation as the environment does, with the neurons a task maps it to;
// an environment that names none (one written in Python) keeps the index alone.
TEST(Report, ObservationLabelsCarryTheEnvironmentsNames) {
  const Task pendulum = load_task("invpend-roboschool");
  EXPECT_THAT(report::observation_labels(pendulum, 5),
              testing::ElementsAre("x (obs 0) -> ALM+ / PVD-", "x_dot (obs 1)", "cos_theta (obs 2)",
                                   "sin_theta (obs 3) -> PLM+ / AVM-", "theta_dot (obs 4)"));
  Task unnamed = pendulum;
  unnamed.environment = "python:my_env";
  EXPECT_THAT(report::observation_labels(unnamed, 2),
              testing::ElementsAre("obs 0 -> ALM+ / PVD-", "obs 1"));
}

}  // namespace
}  // namespace ncp
