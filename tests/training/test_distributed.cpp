// Distributed training (docs/distributed.md): the real CLI under the real mpirun.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "ncp/circuit_io.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

namespace fs = std::filesystem;

#if defined(NCP_MPIEXEC)
constexpr bool kMpiBuilt = true;
const std::string kMpiexec = NCP_MPIEXEC;
#else
constexpr bool kMpiBuilt = false;
const std::string kMpiexec;
#endif

#define SKIP_WITHOUT_MPI()                                                                       \
  if (!kMpiBuilt)                                                                                \
  GTEST_SKIP() << "ncp was built without MPI: install libopenmpi-dev openmpi-bin and configure " \
                  "with -DNCP_WITH_MPI=ON"

// A small run whose rollouts split unevenly over 2 or 3 processes (6 per estimate, 7 per final
// evaluation), with a checkpoint every 5 iterations. Long enough (a few seconds) to kill a
// process in the middle. Method "restarts" with a short patience and a threshold out of reach,
// so that its runs restart (restarts depend on evaluations, which every process must agree on).
const std::string kRun =
    "train mountaincar-gym --set horizon=200 --set objective.rollouts=6 --set objective.filter=3 "
    "--set search.eval_interval=5 --set search.eval_episodes=3 --set success.episodes=7 "
    "--method restarts --set search.restart_patience=10 --set success.threshold=1e9 "
    "--agents 3 --iterations 60 --threads 1 --seed 7 ";

using test::slurp;

struct Shell {
  int exit_code;
  std::string out, err;
};

// Runs a shell script with its output captured; `timeout` guards every mpirun against a hang.
Shell run_shell(const std::string& script, const test::TempDir& dir) {
  const auto out = dir / "shell.out", err = dir / "shell.err";
  const std::string command = "(" + script + ") </dev/null >" + out.string() + " 2>" + err.string();
  const int status = std::system(command.c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return {code, slurp(out), slurp(err)};
}

// Open MPI keeps its own allocations to the end; under the CI's LeakSanitizer those are not
// ours to fix, so they are suppressed (ncp's own leaks are still reported).
std::string lsan_options(const test::TempDir& dir) {
  test::write_file(dir / "lsan-mpi.supp",
                   "leak:libmpi.so\nleak:libopen-pal.so\nleak:libopen-rte.so\nleak:libpmix.so\n"
                   "leak:libhwloc.so\nleak:libevent\n");
  return "LSAN_OPTIONS=\"${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=" +
         (dir / "lsan-mpi.supp").string() + "\" ";
}

std::string mpirun(int processes, const test::TempDir& dir) {
  return lsan_options(dir) + "timeout 300 " + kMpiexec + " -n " + std::to_string(processes) +
         " --oversubscribe --allow-run-as-root ";
}

// Every number and circuit (or network: `best` best.json, `policy` network.json) of a
// finished run (not its timings, which the curves hold).
void expect_same_results(const fs::path& expected, const fs::path& actual,
                         const std::string& best = "best.ncp",
                         const std::string& policy = "circuit.ncp") {
  ASSERT_TRUE(fs::exists(actual / "summary.json")) << actual;
  EXPECT_EQ(nlohmann::json::parse(slurp(expected / "summary.json")),
            nlohmann::json::parse(slurp(actual / "summary.json")));
  ASSERT_TRUE(fs::exists(actual / best)) << actual / best;
  EXPECT_EQ(slurp(expected / best), slurp(actual / best));
  for (int a = 0; a < 3; ++a) {
    const auto file = fs::path("agent-0" + std::to_string(a)) / policy;
    EXPECT_EQ(slurp(expected / file), slurp(actual / file)) << file;
    const auto state = [](const fs::path& run, int agent) {
      auto j = nlohmann::json::parse(
          slurp(run / ("agent-0" + std::to_string(agent)) / "checkpoint.json"));
      return std::make_tuple(j.at("theta"), j.at("objective"), j.at("estimates"), j.at("random"));
    };
    EXPECT_EQ(state(expected, a), state(actual, a)) << "agent " << a;
  }
}

class Distributed : public testing::Test {
 protected:
  // The single-process run every distributed run must reproduce bit for bit.
  static void SetUpTestSuite() {
    if (!kMpiBuilt) return;
    reference_ = new test::TempDir;
    const auto r = test::run_cli(kRun + "--out " + (*reference_ / "run").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete reference_;
    reference_ = nullptr;
  }
  static fs::path reference() { return *reference_ / "run"; }

  static test::TempDir* reference_;
};
test::TempDir* Distributed::reference_ = nullptr;

TEST_F(Distributed, TwoProcessesGiveTheSingleProcessResultBitForBit) {
  SKIP_WITHOUT_MPI();
  test::TempDir dir;
  const auto run = dir / "run";
  const auto r = run_shell(mpirun(2, dir) + NCP_CLI + " " + kRun + "--out " + run.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("distributed over 2 processes"));
  // mpirun's processes write to a pseudo-terminal even here, where the output is captured:
  // the plain progress lines, not the live table's escape codes
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << r.out;
  expect_same_results(reference(), run);
  int restarts = 0;
  const auto summary = nlohmann::json::parse(slurp(run / "summary.json"));
  for (const auto& agent : summary["per_agent"]) restarts += agent["restarts"].get<int>();
  EXPECT_GT(restarts, 0);  // the restarts were exercised across processes
}

// A baseline network under MPI: the ranks exchange its weights as they exchange a circuit's
// parameters, and the run equals the single-process one (networks, summary, checkpoints).
TEST_F(Distributed, NetworkPoliciesGiveTheSingleProcessResult) {
  SKIP_WITHOUT_MPI();
  test::TempDir dir;
  for (const std::string policy : {"mlp:4", "lstm:3"}) {
    SCOPED_TRACE(policy);
    const std::string run = kRun + "--policy " + policy + " ";
    const auto one = dir / ("one-" + policy.substr(0, 4));
    const auto two = dir / ("two-" + policy.substr(0, 4));
    const auto single = test::run_cli(run + "--out " + one.string());
    ASSERT_EQ(single.exit_code, 0) << single.err;
    const auto r = run_shell(mpirun(2, dir) + NCP_CLI + " " + run + "--out " + two.string(), dir);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_THAT(r.out, HasSubstr("distributed over 2 processes"));
    expect_same_results(one, two, "best.json", "network.json");
  }
}

// Early rejection across processes: each stops its share (6 of 12 episodes, filter 3) of a
// candidate's episodes on its own evidence, and the run still equals the single-process one.
// On parking (rewards never positive) also on episodes still running, whose fall below the
// bound travels with their results (2 of 4 episodes, filter 2). With a bounded return
// (objective.max_return) the other process's episodes count as that bound.
TEST_F(Distributed, EarlyRejectionGivesTheSingleProcessResult) {
  SKIP_WITHOUT_MPI();
  const std::string pendulum =
      "train invpend-roboschool --set horizon=200 --set objective.rollouts=12 "
      "--set objective.filter=3 --set search.eval_interval=5 --set search.eval_episodes=3 "
      "--set success.episodes=3 --agents 2 --iterations 30 --threads 1 --seed 3 ";
  const std::string parking =
      "train parking --set objective.rollouts=4 --set objective.filter=2 "
      "--set search.eval_interval=10 --agents 2 --iterations 40 --threads 1 --seed 3 ";
  const std::string bounded =
      "train invpend-roboschool --set horizon=50 --set objective.max_return=60 "
      "--set objective.rollouts=12 --set objective.filter=6 --set search.eval_interval=5 "
      "--set search.eval_episodes=3 --set success.episodes=3 --agents 2 --iterations 30 "
      "--threads 1 --seed 3 ";
  test::TempDir dir;
  for (const auto& [name, command] :
       {std::pair{"pendulum", pendulum}, {"parking", parking}, {"bounded", bounded}}) {
    SCOPED_TRACE(name);
    const auto one = dir / (std::string(name) + "-one"), two = dir / (std::string(name) + "-two");
    const auto single = test::run_cli(command + "--out " + one.string());
    ASSERT_EQ(single.exit_code, 0) << single.err;
    const auto r =
        run_shell(mpirun(2, dir) + NCP_CLI + " " + command + "--out " + two.string(), dir);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    const auto summary = nlohmann::json::parse(slurp(one / "summary.json"));
    EXPECT_EQ(summary, nlohmann::json::parse(slurp(two / "summary.json")));
    EXPECT_GT(summary["per_agent"][0]["rejected_early"].get<int>(), 0);  // exercised
    for (const char* agent : {"agent-00", "agent-01"})
      EXPECT_EQ(slurp(one / agent / "circuit.ncp"), slurp(two / agent / "circuit.ncp"));
  }
}

TEST_F(Distributed, AKilledProcessEndsTheJobAndTheCheckpointResumes) {
  SKIP_WITHOUT_MPI();
  test::TempDir dir;
  const auto run = dir / "run";
  const auto checkpoint = run / "agent-00" / "checkpoint.json";
  // Each process records its pid, then becomes ncp; rank 1 is killed once a checkpoint exists.
  const std::string ranks = "sh -c 'echo $$ > " + (dir / "pid.").string() +
                            "$OMPI_COMM_WORLD_RANK; exec " + NCP_CLI + " " + kRun + "--out " +
                            run.string() + "'";
  const std::string script = mpirun(2, dir) + ranks +
                             " & job=$!; "
                             "for i in $(seq 1200); do [ -f " +
                             checkpoint.string() +
                             " ] && break; sleep 0.05; done; "
                             "kill -9 $(cat " +
                             (dir / "pid.1").string() + "); wait $job";
  const auto killed = run_shell(script, dir);
  EXPECT_NE(killed.exit_code, 0) << killed.out << killed.err;
  EXPECT_NE(killed.exit_code, 124) << "the job hung after a process was killed";
  EXPECT_THAT(killed.err, HasSubstr("rank 1"));
  EXPECT_THAT(killed.err, HasSubstr("signal 9"));
  ASSERT_FALSE(fs::exists(run / "summary.json")) << "the run finished before the kill";

  // The last checkpoint is whole: it parses, names a completed iteration, its circuit loads.
  const auto state = nlohmann::json::parse(slurp(checkpoint));
  EXPECT_GE(state.at("iteration").get<int>(), 5);
  EXPECT_NO_THROW(load_circuit((run / "agent-00" / "circuit.ncp").string()));

  // Resumed on three processes from the run's own record (no TASK), the run ends exactly as
  // the uninterrupted single-process one, and only rank 0 says what it resumes.
  const auto resumed =
      run_shell(mpirun(3, dir) + NCP_CLI + " train --out " + run.string() + " --resume", dir);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out << resumed.err;
  expect_same_results(reference(), run);
  const auto first = resumed.out.find("resuming ");
  ASSERT_NE(first, std::string::npos) << resumed.out;
  EXPECT_EQ(resumed.out.find("resuming ", first + 1), std::string::npos) << resumed.out;
}

TEST_F(Distributed, AFailingProcessEndsTheJobWithItsMessage) {
  SKIP_WITHOUT_MPI();
  test::TempDir dir;
  const auto r = run_shell(mpirun(2, dir) + NCP_CLI + " train no-such-task --iterations 1", dir);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.exit_code, 124) << "the job hung";
  EXPECT_THAT(r.err, HasSubstr("no-such-task"));
  EXPECT_THAT(r.err, HasSubstr("ending the whole job"));
}

TEST(DistributedBuild, WithoutMpiAnMpiStartIsRefused) {
  if (kMpiBuilt)
    GTEST_SKIP() << "built with MPI: AFailingProcessEndsTheJobWithItsMessage covers it";
  test::TempDir dir;
  const auto refused = run_shell(
      std::string("OMPI_COMM_WORLD_SIZE=2 ") + NCP_CLI + " train mountaincar-gym --iterations 1",
      dir);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_THAT(refused.err, HasSubstr("built without MPI"));
}

}  // namespace
}  // namespace ncp
