// `ncp analyze` as a program: every output written, its JSON read back by `ncp view`, and bad
// input refused with one line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

namespace fs = std::filesystem;

TEST(CliAnalyze, WritesEveryOutputAndTheViewerReadsIt) {
  test::TempDir dir;
  const auto out = dir / "analysis";
  const auto r = test::run_cli(
      "analyze mountaincar-gym --circuit trained --episodes 3 --top 4 "
      "--out " +
      out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("mountaincar-gym, circuit trained: 3 episodes (seed 1)"));
  EXPECT_THAT(r.out, HasSubstr("each synapse removed, the 4 largest changes"));
  const auto j = nlohmann::json::parse(test::slurp(out / "ablation.json"));
  EXPECT_EQ(j["task"], "mountaincar-gym");
  EXPECT_EQ(j["episodes"], 3);
  EXPECT_EQ(j["return"], "training");
  EXPECT_EQ(j["neurons"].size(), 11u);
  EXPECT_EQ(j["synapses"].size(), 28u);
  for (const char* key : {"mean", "std", "change"}) {
    EXPECT_TRUE(j["neurons"][0].contains(key)) << key;
    EXPECT_TRUE(j["synapses"][0].contains(key)) << key;
  }
  const double baseline = j["baseline"]["mean"].get<double>();
  for (const auto& n : j["neurons"])
    EXPECT_DOUBLE_EQ(n["change"].get<double>(), n["mean"].get<double>() - baseline);
  EXPECT_EQ(j["sensitivity"]["actions"][0]["mean_magnitude"]["PLM"].get<double>(), 0.0);
  const auto csv = test::slurp(out / "sensitivity.csv");
  EXPECT_TRUE(csv.starts_with("step,a0/")) << csv.substr(0, 40);
  if (fs::exists("/usr/bin/gnuplot")) {
    EXPECT_GT(fs::file_size(out / "importance.png"), 1000u);
    EXPECT_TRUE(fs::exists(out / "importance-synapses.csv"));
  }
  const auto page = dir / "view.html";
  const auto v = test::run_cli("view mountaincar-gym --circuit trained --analysis " +
                               (out / "ablation.json").string() + " --out " + page.string());
  EXPECT_EQ(v.exit_code, 0) << v.err;
  EXPECT_TRUE(fs::exists(page));
}

// Seeds take all 64 bits, in the file too.
TEST(CliAnalyze, TheViewerReadsTheLargestSeed) {
  test::TempDir dir;
  const auto r =
      test::run_cli("analyze parking --circuit trained --seed 18446744073709551615 --out " +
                    (dir / "a").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto v =
      test::run_cli("view parking --circuit trained --analysis " +
                    (dir / "a" / "ablation.json").string() + " --out " + (dir / "v.html").string());
  EXPECT_EQ(v.exit_code, 0) << v.err;
}

TEST(CliAnalyze, BadInputGivesOneLineAndNonzeroExit) {
  struct Case {
    std::string args, expected;
  } cases[] = {
      {"analyze no-such-task", "no such task file or built-in task"},
      {"analyze mountaincar-gym --circuit /nonexistent.ncp", "no such circuit file"},
      {"analyze mountaincar-gym --episodes 0", "--episodes"},
      {"analyze mountaincar-gym --top -1", "--top"},
      {"analyze mountaincar-gym --out /proc/no/such", "--out /proc/no/such: cannot create"},
  };
  for (const auto& c : cases) {
    const auto r = test::run_cli(c.args);
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.expected)) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  }
}

}  // namespace
}  // namespace ncp
