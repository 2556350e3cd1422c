// Interrupting the real `ncp train` process (Ctrl-C and kill -9) and resuming gives exactly
// the result of an uninterrupted run.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ncp/circuit_io.hpp"
#include "test_support.hpp"

namespace ncp {
namespace {

const std::string kTrain =
    std::string(NCP_CLI) +
    " train mountaincar-gym --set horizon=300 --set objective.rollouts=8 --set objective.filter=4 "
    "--set search.eval_interval=5 --set search.eval_episodes=4 --set success.episodes=10 "
    "--agents 2 --iterations 1500 --seed 9 --threads 2";

nlohmann::json summary(const std::filesystem::path& dir) {
  return nlohmann::json::parse(std::ifstream(dir / "summary.json"));
}

// Starts the run, sends `signal` `delay` seconds after the first checkpoint appeared (the
// run is then under way, with its signal handlers installed, and far from its end), returns
// the exit code.
int run_and_signal(const std::filesystem::path& out, const char* signal, double delay) {
  const std::string checkpoint = (out / "agent-00" / "checkpoint.json").string();
  const std::string script = "( " + kTrain + " --out " + out.string() +
                             " >/dev/null 2>&1 & pid=$!; for i in $(seq 3000); do [ -e " +
                             checkpoint + " ] && break; sleep 0.01; done; sleep " +
                             std::to_string(delay) + "; kill -" + signal +
                             " $pid; wait $pid; exit $? )";
  const int status = std::system(script.c_str());
  return WEXITSTATUS(status);
}

void expect_same_run(const std::filesystem::path& a, const std::filesystem::path& b) {
  const auto sa = summary(a), sb = summary(b);
  ASSERT_EQ(sa["per_agent"].size(), sb["per_agent"].size());
  for (std::size_t i = 0; i < sa["per_agent"].size(); ++i) {
    EXPECT_EQ(sa["per_agent"][i]["final_mean"], sb["per_agent"][i]["final_mean"]);
    EXPECT_EQ(sa["per_agent"][i]["average_over_training"],
              sb["per_agent"][i]["average_over_training"]);
    EXPECT_EQ(sa["per_agent"][i]["environment_steps"], sb["per_agent"][i]["environment_steps"]);
    const auto name = "agent-0" + std::to_string(i) + "/circuit.ncp";
    EXPECT_EQ(read_text_file(a / name), read_text_file(b / name));
  }
}

class Interrupt : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    reference_ = new test::TempDir;
    ASSERT_EQ(
        std::system((kTrain + " --out " + (*reference_ / "run").string() + " >/dev/null").c_str()),
        0);
  }
  static void TearDownTestSuite() { delete reference_; }
  static test::TempDir* reference_;
};
test::TempDir* Interrupt::reference_ = nullptr;

TEST_F(Interrupt, CtrlCThenResume) {
  test::TempDir dir;
  const auto out = dir / "run";
  const int code = run_and_signal(out, "INT", 0.1);
  if (code == 0) GTEST_SKIP() << "the run finished before the signal; nothing was interrupted";
  EXPECT_EQ(code, 130);
  EXPECT_FALSE(std::filesystem::exists(out / "summary.json"));
  ASSERT_EQ(std::system((kTrain + " --out " + out.string() + " --resume >/dev/null").c_str()), 0);
  expect_same_run(*reference_ / "run", out);
}

TEST_F(Interrupt, KillNineThenResume) {
  test::TempDir dir;
  const auto out = dir / "run";
  const int code = run_and_signal(out, "9", 0.2);
  if (code == 0) GTEST_SKIP() << "the run finished before the signal; nothing was interrupted";
  // Whatever was on disk at the kill is consistent: every checkpoint parses.
  for (const char* agent : {"agent-00", "agent-01"}) {
    const auto file = out / agent / "checkpoint.json";
    if (std::filesystem::exists(file)) {
      EXPECT_TRUE(nlohmann::json::parse(read_text_file(file)).is_object()) << file;
    }
  }
  ASSERT_EQ(std::system((kTrain + " --out " + out.string() + " --resume >/dev/null").c_str()), 0);
  expect_same_run(*reference_ / "run", out);
}

}  // namespace
}  // namespace ncp
