// `ncp train` through the real binary: its outputs, `ncp run` repeating an agent's final
// evaluation, and bad input refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

TEST(CliTrain, WritesOutputsAndRejectsBadInput) {
  test::TempDir dir;
  const std::string common =
      "train mountaincar-gym --set horizon=100 --set objective.rollouts=4 --set objective.filter=2 "
      "--set search.eval_interval=5 --set search.eval_episodes=3 --set success.episodes=5 ";
  const auto r =
      test::run_cli(common + "--agents 2 --iterations 10 --out " + (dir / "run").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"run.json", "summary.json", "best.ncp", "agent-00/curve.csv",
                        "agent-01/circuit.ncp", "agent-01/checkpoint.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / "run" / f)) << f;
  // `ncp run` with the recorded seed repeats an agent's final evaluation exactly.
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "run" / "summary.json"));
  const auto& agent = summary["per_agent"][1];
  const auto rerun =
      test::run_cli(common.substr(std::string("train").size()).insert(0, "run") + "--circuit " +
                    (dir / "run" / "agent-01" / "circuit.ncp").string() + " --episodes " +
                    std::to_string(agent["final_episodes"].get<int>()) + " --seed " +
                    std::to_string(agent["final_seed"].get<std::uint64_t>()) + " --json");
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  EXPECT_EQ(nlohmann::json::parse(rerun.out)["mean"].get<double>(),
            agent["final_mean"].get<double>());
  const auto again =
      test::run_cli(common + "--agents 2 --iterations 10 --out " + (dir / "run").string());
  EXPECT_NE(again.exit_code, 0);
  EXPECT_THAT(again.err, HasSubstr("holds another run"));
  const auto zero = test::run_cli(common + "--agents 0");
  EXPECT_NE(zero.exit_code, 0);
  const auto bad_k = test::run_cli("train mountaincar-gym --set objective.filter=21");
  EXPECT_NE(bad_k.exit_code, 0);
  EXPECT_THAT(bad_k.err, HasSubstr("cannot exceed"));
  const auto unwritable = test::run_cli(common + "--iterations 1 --out /proc/ncp-run");
  EXPECT_NE(unwritable.exit_code, 0);
  EXPECT_THAT(unwritable.err, HasSubstr("cannot create directory"));
}

}  // namespace
}  // namespace ncp
