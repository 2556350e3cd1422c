// `ncp run` through the real binary: the reference circuits' returns as JSON on mountain car,
// parking and the Roboschool pendulum, and bad input refused with one line; `ncp trace`'s
// account of the actions.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "test_support.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace ncp {
namespace {

TEST(CliRun, JsonOnTheReferenceCircuit) {
  const auto r = test::run_cli("run mountaincar-gym --circuit " +
                               test::reference("mountaincar_gym_tw_optimized.bnn").string() +
                               " --episodes 100 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["mean"].get<double>(), 99.0);
  EXPECT_EQ(j["returns"].size(), 100u);
  EXPECT_EQ(j["terminated"].get<int>(), 100);
  for (const char* key : {"std", "min", "max"}) EXPECT_TRUE(j.contains(key)) << key;
  const auto one = test::run_cli("run mountaincar-gym --episodes 1");
  EXPECT_THAT(one.out, HasSubstr("mountaincar-gym: 1 episode (seed 1)"));
  EXPECT_THAT(one.out, HasSubstr("0/1 episode ended by the environment"));
}

TEST(CliRun, BadInputGivesOneLineAndNonzeroExit) {
  struct Case {
    std::string args, expected;
  } cases[] = {
      {"run no-such-task", "no such task file or built-in task"},
      {"run mountaincar-gym --circuit /nonexistent.bnn", "no such circuit file"},
      {"run mountaincar-gym --episodes 0", "--episodes"},
      {"run mountaincar-gym --set objective.filter=99", "cannot exceed"},
      {"circuit show /etc/hostname", "the first statement must be 'ncp-circuit 1'"},
  };
  for (const auto& c : cases) {
    const auto r = test::run_cli(c.args);
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.expected)) << c.args << ": " << r.err;
  }
}

TEST(EnvParking, CliRunOnTheReferenceCircuit) {
  const auto r = ncp::test::run_cli("run parking --circuit " +
                                    ncp::test::reference("parking_tw_13neurons.bnn").string() +
                                    " --episodes 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["mean"].get<double>(), -8.34, 0.1);
  EXPECT_EQ(j["std"].get<double>(), 0.0);
  EXPECT_EQ(j["steps"][0].get<int>(), 320);
}

// The acceptance command, through the real binary (the model is compiled in).
TEST(EnvInvpendRoboschool, CliRunReportsBothReturns) {
  const auto r =
      ncp::test::run_cli("run invpend-roboschool --circuit " +
                         ncp::test::reference("invpend_roboschool_tw_optimized.bnn").string() +
                         " --episodes 50 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& steps : j["steps"]) EXPECT_EQ(steps.get<int>(), 1000);
  EXPECT_GE(j["mean"].get<double>(), 1180.0);
  EXPECT_EQ(j["environment_return"]["mean"].get<double>(), 1000.0);
  EXPECT_TRUE(j["success"].get<bool>());
}

// `ncp trace --out FILE` says how the episode used each action and where each motor neuron
// was against the motor range, the check docs/training.md gives for a first-stage pump: the
// built-in two-sided pump pushes both ways, the one-sided trained pump one way only.
TEST(CliTrace, SaysWhichWayEachActionPushed) {
  const test::TempDir dir;
  const auto csv = (dir / "trace.csv").string();
  auto r = test::run_cli("trace mountaincar-rllab-goal --seed 1 --out " + csv);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::smatch m;
  const std::regex line(
      R"(action0: > 0 on ([0-9.]+) % of the steps, < 0 on ([0-9.]+) %, from (\S+) to (\S+)\n)");
  ASSERT_TRUE(std::regex_search(r.out, m, line)) << r.out;
  EXPECT_GT(std::stod(m[1]), 20.0);
  EXPECT_GT(std::stod(m[2]), 20.0);
  EXPECT_LT(std::stod(m[3]), 0.0);
  EXPECT_GT(std::stod(m[4]), 0.0);
  // Each motor neuron against the motor range, outside which the mapping is flat: the
  // two-sided pump's FWD never leaves it.
  const std::regex fwd(
      R"(\n  FWD \(action0 \+\): (\S+) to (\S+) mV; below the motor range \[-60, 0\] mV on ([0-9.]+) % of the steps, above it on ([0-9.]+) %\n)");
  ASSERT_TRUE(std::regex_search(r.out, m, fwd)) << r.out;
  EXPECT_LT(std::stod(m[1]), std::stod(m[2]));
  EXPECT_EQ(std::stod(m[3]), 0.0);
  EXPECT_THAT(r.out, HasSubstr("\n  REV (action0 -): "));
  r = test::run_cli("trace mountaincar-rllab-goal --circuit trained-mountaincar-rllab-pump --out " +
                    csv);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(std::regex_search(r.out, m, line)) << r.out;
  EXPECT_EQ(std::stod(m[1]), 0.0);
  EXPECT_EQ(std::stod(m[2]), 100.0);
  // Two actions, a line each; none when the CSV itself goes to standard output.
  r = test::run_cli("trace parking --out " + csv);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\n  action0: > 0 on 100.0 % of the steps"));
  EXPECT_THAT(r.out, HasSubstr("\n  action1: "));
  r = test::run_cli("trace parking-4dof --out " + csv);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* neuron :
       {"FWD (action0 +)", "REV (action0 -)", "LFT (action1 +)", "RGT (action1 -)"})
    EXPECT_THAT(r.out, HasSubstr(std::string("\n  ") + neuron + ": ")) << neuron;
  EXPECT_THAT(r.out, HasSubstr("mV; below the motor range [-60, -20] mV on "));
  r = test::run_cli("trace parking");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, Not(HasSubstr("of the steps")));
}

}  // namespace
}  // namespace ncp
