// `ncp train` through the real binary: its outputs, `ncp run` repeating an agent's final
// evaluation, and bad input refused.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "test_support.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace ncp {
namespace {

// With early rejection the running means over training skip the stopped estimates, and the
// summary says over how many they are; Algorithm 1's own runs average every estimate.
TEST(CliTrain, SaysWhatTheAveragesOverTrainingAreOver) {
  test::TempDir dir;
  const std::string run = "train parking --agents 1 --iterations 200 --seed 2 --out ";
  const auto r = test::run_cli(run + (dir / "restarts").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "restarts" / "summary.json"));
  const auto& agent = summary["per_agent"][0];
  const double estimates = agent["objective_estimates"].get<double>();
  const double complete = estimates - agent["rejected_early"].get<double>();
  ASSERT_LT(complete, estimates);
  EXPECT_THAT(r.out, HasSubstr(fmt::format("averages over training are over the {:.0f}% of "
                                           "objective estimates that ran to the end",
                                           100 * complete / estimates)));
  const auto paper = test::run_cli(run + (dir / "paper").string() + " --method paper");
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  EXPECT_THAT(paper.out, Not(HasSubstr("averages over training are over")));
}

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

// `ncp train --out DIR --resume` needs no command: the run's record has it, and a larger
// --iterations extends the run to what a run of that budget gives.
TEST(CliTrain, ResumesARunFromItsRecordAndExtendsIt) {
  test::TempDir dir;
  const std::string settings =
      "train mountaincar-gym --circuit trained --seed 3 --agents 2 --set horizon=100 "
      "--set objective.rollouts=4 --set objective.filter=2 --set search.eval_interval=5 "
      "--set search.eval_episodes=3 --set success.episodes=5 ";
  const auto first = test::run_cli(settings + "--iterations 10 --out " + (dir / "a").string());
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const auto extended =
      test::run_cli("train --out " + (dir / "a").string() + " --resume --iterations 20");
  ASSERT_EQ(extended.exit_code, 0) << extended.err;
  EXPECT_THAT(extended.out,
              HasSubstr("task mountaincar-gym with the run's circuit, seed 3, 2 agents, 20 "
                        "iterations, settings --set horizon=100 --set objective.rollouts=4"));
  const auto whole = test::run_cli(settings + "--iterations 20 --out " + (dir / "b").string());
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const auto summary = [&](const char* run) {
    return nlohmann::json::parse(std::ifstream(dir / run / "summary.json"));
  };
  EXPECT_EQ(summary("a"), summary("b"));
  EXPECT_TRUE(std::filesystem::exists(dir / "a" / "summary-2-agents-10-iterations.json"));
  // What the record cannot take, and what is missing.
  const auto circuit =
      test::run_cli("train --out " + (dir / "a").string() + " --resume --circuit tw");
  EXPECT_NE(circuit.exit_code, 0);
  EXPECT_THAT(circuit.err, HasSubstr("continues the run in " + (dir / "a").string() +
                                     " with its own circuit: drop --circuit"));
  const auto changed =
      test::run_cli("train --out " + (dir / "a").string() + " --resume --set search.stall_limit=3");
  EXPECT_NE(changed.exit_code, 0);
  EXPECT_THAT(changed.err, HasSubstr("search.stall_limit (50 then, 3 now)"));
  const auto none = test::run_cli("train --out " + (dir / "c").string() + " --resume");
  EXPECT_NE(none.exit_code, 0);
  EXPECT_THAT(none.err, HasSubstr("holds no run to resume"));
  const auto no_task = test::run_cli("train --iterations 3");
  EXPECT_NE(no_task.exit_code, 0);
  EXPECT_THAT(no_task.err, HasSubstr("TASK is required (or --out DIR --resume"));
}

// --stop-when-solved: a circuit that already solves the task (started without symmetry-breaking
// noise) stops at its first evaluation.
TEST(CliTrain, StopWhenSolvedEndsAnAgentAtItsFirstConfirmedSuccess) {
  test::TempDir dir;
  const auto r = test::run_cli(
      "train mountaincar-gym --circuit trained --stop-when-solved --agents 2 --iterations 40 "
      "--set search.symmetry_breaking=false --set search.eval_interval=5 --set "
      "success.episodes=10 --out " +
      (dir / "run").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("solved  (stopped at iteration 0)"));
  EXPECT_THAT(r.out, HasSubstr("  ETA at most "));  // the budget's, which agents may not spend
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "run" / "summary.json"));
  EXPECT_EQ(summary["per_agent"][1]["iterations"], 0);
  EXPECT_EQ(summary["per_agent"][1]["stopped_solved"], true);
  const auto paper = test::run_cli("train mountaincar-gym --method paper --stop-when-solved");
  EXPECT_NE(paper.exit_code, 0);
  EXPECT_THAT(paper.err, HasSubstr("--set search.stop_when_solved: 'search.stop_when_solved' "
                                   "needs method \"restarts\""));
}

// A task file based on a built-in one trains and resumes from its record; a base changed since
// the run is caught by the run's command and restored from the record (run.json holds every
// resolved setting).
TEST(CliTrain, ATaskBasedOnAnotherTrainsAndResumesFromItsRecord) {
  test::TempDir dir;
  const auto task = dir / "quick.toml";
  const auto base = dir / "quick-base.toml";
  test::write_file(base,
                   "base = 'mountaincar-gym'\nname = 'quick-base'\nhorizon = 100\n"
                   "[objective]\nrollouts = 4\nfilter = 2\n[search]\neval_interval = 5\n"
                   "eval_episodes = 3\n[success]\nepisodes = 5\n");
  test::write_file(task, "base = 'quick-base.toml'\nname = 'quick'\n[search]\nagents = 2\n");
  const auto out = (dir / "run").string();
  const auto first = test::run_cli("train " + task.string() + " --iterations 6 --out " + out);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "run" / "summary.json"));
  EXPECT_EQ(summary["task"], "quick");
  EXPECT_EQ(summary["agents"], 2);
  const auto extended = test::run_cli("train --out " + out + " --resume --iterations 8");
  ASSERT_EQ(extended.exit_code, 0) << extended.err;
  EXPECT_THAT(extended.out, HasSubstr("task " + task.string() + " with the run's circuit"));
  test::write_file(base, test::slurp(base) + "stall_limit = 3\n");  // under [success]: bad
  const auto broken = test::run_cli("train --out " + out + " --resume");
  EXPECT_NE(broken.exit_code, 0);
  EXPECT_THAT(broken.err, HasSubstr(base.string() + ":12: unknown key 'success.stall_limit'"));
  // A base changed since: the run's command is refused; its record restores the run's settings.
  test::write_file(base, "base = 'mountaincar-gym'\nname = 'quick-base'\nhorizon = 90\n");
  const auto changed = test::run_cli("train " + task.string() + " --out " + out + " --resume");
  EXPECT_NE(changed.exit_code, 0);
  EXPECT_THAT(changed.err, HasSubstr("horizon"));
  const auto restored = test::run_cli("train --out " + out + " --resume");
  ASSERT_EQ(restored.exit_code, 0) << restored.err;
  EXPECT_THAT(restored.out, HasSubstr("--set horizon=100"));
}

// A baseline network (issue #18): trained, saved as a network file that `ncp run` and
// `ncp trace` read, and refused where a circuit is needed.
TEST(CliTrain, TrainsANetworkPolicyThatRunAndTraceRead) {
  test::TempDir dir;
  const std::string settings =
      " mountaincar-gym --set horizon=100 --set objective.rollouts=4 --set objective.filter=2 "
      "--set search.eval_interval=5 --set search.eval_episodes=3 --set success.episodes=5 ";
  const auto run_dir = dir / "mlp";
  const auto r = test::run_cli("train" + settings + "--policy mlp:4 --agents 2 --iterations 10 " +
                               "--out " + run_dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("policy mlp:4 (17 weights)"));  // 2 inputs, 4 tanh units, 1 output
  for (const char* f : {"best.json", "agent-01/network.json", "agent-01/checkpoint.json"})
    EXPECT_TRUE(std::filesystem::exists(run_dir / f)) << f;
  EXPECT_FALSE(std::filesystem::exists(run_dir / "best.ncp"));
  const auto summary = nlohmann::json::parse(std::ifstream(run_dir / "summary.json"));
  EXPECT_EQ(summary["policy"], "mlp:4");
  EXPECT_EQ(summary["parameters"], 17);
  const auto& agent = summary["per_agent"][1];
  EXPECT_EQ(agent["network"], "agent-01/network.json");
  const auto file = (run_dir / "agent-01" / "network.json").string();
  const auto rerun =
      test::run_cli("run" + settings + "--circuit " + file + " --episodes " +
                    std::to_string(agent["final_episodes"].get<int>()) + " --seed " +
                    std::to_string(agent["final_seed"].get<std::uint64_t>()) + " --json");
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  const auto j = nlohmann::json::parse(rerun.out);
  EXPECT_EQ(j["policy"], "mlp:4");
  EXPECT_EQ(j["mean"].get<double>(), agent["final_mean"].get<double>());
  const auto trace = test::run_cli("trace" + settings + "--circuit " + file);
  ASSERT_EQ(trace.exit_code, 0) << trace.err;
  EXPECT_THAT(trace.out, HasSubstr("step,obs0,obs1,action0,reward,training_reward,unit0,unit1,"
                                   "unit2,unit3\n"));
  // Resuming continues the network run (its identity holds the network and its settings), from
  // its own record too, and more iterations extend it.
  const auto resumed =
      test::run_cli("train --out " + run_dir.string() + " --resume --iterations 15");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_THAT(resumed.out, HasSubstr("with the run's network, seed 1, 2 agents, 15 iterations"));
  const auto shorter = test::run_cli("train" + settings + "--policy mlp:4 --agents 2 " +
                                     "--iterations 10 --out " + run_dir.string() + " --resume");
  EXPECT_NE(shorter.exit_code, 0);  // fewer iterations: refused, naming them
  EXPECT_THAT(shorter.err, HasSubstr("has 15 iterations; 10 would cut it short"));
  const auto analyze = test::run_cli("analyze" + settings + "--circuit " + file);
  EXPECT_NE(analyze.exit_code, 0);
  EXPECT_THAT(analyze.err, HasSubstr(file + ": a network policy, not a circuit"));
  const auto bad = test::run_cli("train" + settings + "--policy mlp:0 --iterations 1");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, HasSubstr("--policy"));
  const auto both = test::run_cli("train" + settings + "--policy lstm:2 --circuit tw");
  EXPECT_NE(both.exit_code, 0);
  EXPECT_THAT(both.err, HasSubstr("drop --circuit tw"));
}

}  // namespace
}  // namespace ncp
