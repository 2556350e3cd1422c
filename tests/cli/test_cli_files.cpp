// Files and settings the CLI refuses with one message and a nonzero exit: a FIFO as the output,
// /dev/zero as a circuit, a task number past its maximum, a trace step out of range.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "ncp/task.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

namespace fs = std::filesystem;
using test::error_of;

TEST(AtomicWrite, CliRefusesAFifoWithOneLineAndNonzeroExit) {
  test::TempDir dir;
  const auto fifo = dir / "tw.ncp";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto r = test::run_cli("circuit convert tw " + fifo.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr(fifo.string() + ": not a regular file"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(fs::is_fifo(fifo));
}

TEST(ReadTextFile, CliRefusesDevZeroAsACircuit) {
  const auto r = test::run_cli("circuit show /dev/zero");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("/dev/zero: not a regular file"));
}

// A directory in the working directory named like a built-in circuit (an export folder "tw")
// does not shadow it, also when the task names the circuit itself; a directory named like no
// built-in is refused as a directory.
TEST(CircuitLookup, ADirectoryDoesNotShadowABuiltInCircuit) {
  test::TempDir dir;
  fs::create_directory(dir / "tw");
  fs::create_directory(dir / "mine");
  const auto in_dir = [&](const std::string& args) {
    return "cd " + test::quote(dir.path()) + " && " + test::quote(NCP_CLI) + " " + args;
  };
  EXPECT_EQ(test::shell(in_dir("run mountaincar-gym --episodes 1"), dir / "a.log"), 0)
      << test::slurp(dir / "a.log");
  EXPECT_EQ(test::shell(in_dir("circuit show tw"), dir / "b.log"), 0) << test::slurp(dir / "b.log");
  EXPECT_EQ(test::shell(in_dir("circuit show mine"), dir / "c.log"), 1);
  EXPECT_THAT(test::slurp(dir / "c.log"), HasSubstr("mine: is a directory, not a circuit file"));
}

TEST(TaskLimits, UnfoldsHaveAFiniteMaximum) {
  const std::vector<std::string> huge{"model.unfolds=2000000000"};
  const auto message = error_of([&] { load_task("mountaincar-gym", huge); });
  EXPECT_THAT(message, HasSubstr("'model.unfolds' must be at most 10000, got 2000000000"));
  const std::vector<std::string> at_limit{"model.unfolds=10000"};
  EXPECT_EQ(load_task("mountaincar-gym", at_limit).solver.unfolds, 10000);
  const auto r = test::run_cli(
      "simulate mountaincar-gym --set model.unfolds=2000000000 "
      "--observations /dev/null");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("'model.unfolds' must be at most 10000"));
}

TEST(TraceFile, PlotActivityRejectsAHugeStep) {
  test::TempDir dir;
  test::write_file(dir / "t.csv",
                   "step,obs0,obs1,action0,reward,training_reward,PVD,PLM,AVA,AVD,PVC,AVB,AVM,ALM,"
                   "DVA,FWD,REV\n1e10,0,0,0,0,0,-70,-70,-70,-70,-70,-70,-70,-70,-70,-70,-70\n");
  const auto r = test::run_cli("plot activity mountaincar-gym --trace " + (dir / "t.csv").string() +
                               " --out " + (dir / "activity").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr((dir / "t.csv").string() + ":2: step '1e10'"));
}

}  // namespace
}  // namespace ncp
