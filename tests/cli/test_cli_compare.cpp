// `ncp compare` through the real binary: one run directory per policy, the tables agreeing with
// the runs, --resume re-reading finished runs, and bad --policies refused. Timings are printed
// and recorded, never checked.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "ncp/report.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

namespace fs = std::filesystem;

const std::string kSmall =
    "compare mountaincar-gym --set horizon=100 --set objective.rollouts=4 "
    "--set objective.filter=2 --set search.eval_interval=5 --set search.eval_episodes=3 "
    "--set success.episodes=5 --agents 2 --iterations 10 ";

const std::string kHeader =
    "label,policy,kind,parameters,agents,successful_agents,final_mean,final_std,"
    "final_successful_mean,final_successful_std,average_over_training_mean,"
    "average_over_training_std,first_success_steps_median,agents_reaching_threshold,"
    "training_seconds,wall_seconds,step_nanoseconds";

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  for (std::string field; std::getline(in, field, ',');) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) rows.push_back(split(line));
  return rows;
}

// comparison.json without what a re-run measures again.
nlohmann::json without_timings(nlohmann::json j) {
  for (auto& row : j["policies"])
    for (const char* key : {"wall_seconds", "step_nanoseconds"}) row.erase(key);
  return j;
}

TEST(CliCompare, TrainsEveryPolicyAndWritesTheTables) {
  test::TempDir dir;
  const auto out = dir / "cmp";
  const std::string command =
      kSmall + "--policies circuit,circuit:random,mlp:4,lstm:2 --out " + out.string();
  const auto r = test::run_cli(command);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("| policy | parameters | solved |"));
  const auto json = nlohmann::json::parse(std::ifstream(out / "comparison.json"));
  EXPECT_EQ(json["task"], "mountaincar-gym");
  EXPECT_EQ(json["agents"], 2);
  EXPECT_EQ(json["iterations"], 10);
  const std::vector<std::string> labels = {"circuit", "circuit-random", "mlp-4", "lstm-2"};
  ASSERT_EQ(json["policies"].size(), labels.size());
  const auto csv = read_csv(out / "comparison.csv");
  ASSERT_EQ(csv.size(), labels.size() + 1);
  const auto columns = split(kHeader);
  EXPECT_EQ(csv[0], columns);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const auto& row = json["policies"][i];
    EXPECT_EQ(row["label"], labels[i]);
    for (const char* key :
         {"policy", "kind", "parameters", "agents", "successful_agents", "final_return",
          "final_return_successful", "average_return_over_training", "complete_estimates_share",
          "first_success_steps_median", "agents_reaching_threshold", "training_seconds",
          "wall_seconds", "step_nanoseconds"})
      EXPECT_TRUE(row.contains(key)) << labels[i] << " " << key;
    EXPECT_EQ(csv[i + 1].size(), columns.size()) << labels[i];
    EXPECT_EQ(csv[i + 1][0], labels[i]);
    EXPECT_TRUE(fs::exists(out / labels[i] / "summary.json")) << labels[i];
  }
  EXPECT_EQ(json["policies"][0]["kind"], "circuit");
  EXPECT_EQ(json["policies"][2]["kind"], "mlp");
  EXPECT_EQ(json["policies"][2]["parameters"], 17);  // 2 inputs, 4 tanh units, 1 output
  EXPECT_EQ(json["policies"][3]["kind"], "lstm");
  EXPECT_EQ(json["policies"][3]["parameters"], 43);  // 4*2*(2+2) + 4*2 + 1*2 + 1
  const auto summary = nlohmann::json::parse(std::ifstream(out / "mlp-4" / "summary.json"));
  EXPECT_EQ(summary["successful_agents"], json["policies"][2]["successful_agents"]);
  EXPECT_EQ(csv[3][5], std::to_string(summary["successful_agents"].get<int>()));
  EXPECT_THAT(test::slurp(out / "comparison.md"), HasSubstr("| mlp-4 | 17 | "));
  EXPECT_TRUE(fs::exists(out / "curves.csv"));
  if (!report::Tools::find().gnuplot.empty()) {
    for (const char* f : {"curves.png", "curves.svg", "curves.gp"})
      EXPECT_TRUE(fs::exists(out / f) && fs::file_size(out / f) > 0) << f;
  }

  const auto again = test::run_cli(command);
  EXPECT_NE(again.exit_code, 0);
  EXPECT_THAT(again.err, HasSubstr("circuit: "));
  EXPECT_THAT(again.err, HasSubstr("holds another run"));
  const auto resumed = test::run_cli(command + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(without_timings(nlohmann::json::parse(std::ifstream(out / "comparison.json"))),
            without_timings(json));
}

// An interrupted comparison leaves policies without a run directory: --resume starts them.
TEST(CliCompare, ResumeStartsPoliciesThatHaveNoRunYet) {
  test::TempDir dir;
  const auto out = dir / "cmp";
  ASSERT_EQ(test::run_cli(kSmall + "--policies mlp:4 --out " + out.string()).exit_code, 0);
  const auto r = test::run_cli(kSmall + "--policies mlp:4,mlp:3 --resume --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "mlp-3" / "summary.json"));
  const auto json = nlohmann::json::parse(std::ifstream(out / "comparison.json"));
  EXPECT_EQ(json["policies"].size(), 2u);
}

TEST(CliCompare, RefusesBadPolicies) {
  test::TempDir dir;
  for (const char* list : {"mlp:0", "foo", "mlp:4,mlp:4", "circuit:no-such-circuit"}) {
    const auto r = test::run_cli(kSmall + "--policies " + list + " --out " + (dir / "x").string());
    EXPECT_NE(r.exit_code, 0) << list;
    EXPECT_THAT(r.err, HasSubstr("--policies")) << list;
    EXPECT_FALSE(fs::exists(dir / "x")) << list;  // refused before any training
  }
  const auto resume = test::run_cli(kSmall + "--resume");
  EXPECT_NE(resume.exit_code, 0);
  EXPECT_THAT(resume.err, HasSubstr("--resume"));
}

}  // namespace
}  // namespace ncp
