// Runs that grow: a finished run resumed with more iterations or agents, and a run resumed
// from its own record (run.json) without its command.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/search.hpp"
#include "short_runs.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TrainOptions options(int agents, int iterations, const fs::path& out = {}, bool resume = false) {
  TrainOptions o;
  o.agents = agents;
  o.iterations = iterations;
  o.seed = 5;
  o.out_dir = out;
  o.resume = resume;
  return o;
}

void expect_same_agent(const AgentResult& a, const AgentResult& b) {
  EXPECT_EQ(a.policy.parameters(), b.policy.parameters()) << a.agent;
  EXPECT_EQ(a.final_mean, b.final_mean) << a.agent;
  EXPECT_EQ(a.environment_steps, b.environment_steps) << a.agent;
  EXPECT_EQ(a.average_over_training, b.average_over_training) << a.agent;
  EXPECT_EQ(a.restarts, b.restarts) << a.agent;
}

json read_json(const fs::path& file) {
  return json::parse(std::ifstream(file));
}

class Extend : public testing::TestWithParam<SearchMethod> {
 protected:
  // A restarting search whose first progress window (iterations 0 to 20) outlasts the shorter
  // budget (17): no restart is withheld there, and the longer budget restarts at 20. The
  // shorter one ends two iterations after its last evaluation, so that its result (the best
  // evaluated theta) is not where its search stands.
  static Task task() {
    return GetParam() == SearchMethod::paper
               ? test::small_task()
               : test::restarting_task({"search.restart_patience=20"});
  }
};
INSTANTIATE_TEST_SUITE_P(Each, Extend, testing::Values(SearchMethod::paper, SearchMethod::restarts),
                         [](const auto& p) { return std::string(to_string(p.param)); });

TEST_P(Extend, MoreIterationsContinueEveryAgentAsARunOfThatBudget) {
  const Task task = this->task();
  const Circuit tw = load_circuit("tw");
  test::TempDir dir;
  const auto shorter = train(task, tw, options(4, 17, dir.path()));
  const auto extended = train(task, tw, options(4, 60, dir.path(), true));
  const auto longer = train(task, tw, options(4, 60));
  EXPECT_EQ(extended.extended_from, 17);
  for (int a = 0; a < 4; ++a) {
    EXPECT_EQ(shorter.agents[a].restart_withheld_iteration, -1);
    expect_same_agent(extended.agents[a], longer.agents[a]);
    if (GetParam() == SearchMethod::restarts) {
      EXPECT_GT(longer.agents[a].restarts, 0);
    }
  }
  // The shorter run's results are kept under names that give its size.
  EXPECT_EQ(read_json(dir / "summary-4-agents-17-iterations.json")["iterations"], 17);
  EXPECT_EQ(load_circuit((dir / "best-4-agents-17-iterations.ncp").string()).parameters(),
            shorter.agents[shorter.best_agent].policy.parameters());
  EXPECT_EQ(read_json(dir / "summary.json")["iterations"], 60);
  const auto run = read_json(dir / "run.json");
  EXPECT_EQ(run["iterations"], 60);
  EXPECT_EQ(run["extensions"], json::parse(R"([{"agents": 4, "iterations": 17}])"));
  // Resumed again at the new size, the run is the same run.
  const auto again = train(task, tw, options(4, 60, dir.path(), true));
  for (int a = 0; a < 4; ++a) expect_same_agent(again.agents[a], extended.agents[a]);
}

TEST(Grow, AWithheldRestartIsRecordedAtTheBudgetsEnd) {
  // patience 20: the window a run opens at its first evaluation (iteration 0) closes at 20,
  // within the last 20 iterations of a 30-iteration budget, where a new run would have no time
  // to show progress.
  const Task task = test::restarting_task({"search.restart_patience=20"});
  const auto result = train(task, load_circuit("tw"), options(4, 30));
  int withheld = 0;
  for (const auto& a : result.agents)
    if (a.restart_withheld_iteration >= 0) {
      EXPECT_EQ(a.restart_withheld_iteration, 20);
      EXPECT_EQ(a.restarts, 0);
      ++withheld;
    }
  EXPECT_GT(withheld, 0);
}

TEST(Grow, MoreAgentsAddAgentsAndLeaveTheOthersAsTheyWere) {
  const Task task = test::restarting_task();
  const Circuit tw = load_circuit("tw");
  test::TempDir dir;
  train(task, tw, options(2, 20, dir.path()));
  const auto grown = train(task, tw, options(3, 20, dir.path(), true));
  const auto whole = train(task, tw, options(3, 20));
  for (int a = 0; a < 3; ++a) expect_same_agent(grown.agents[a], whole.agents[a]);
  EXPECT_TRUE(fs::exists(dir / "summary-2-agents-20-iterations.json"));
  EXPECT_EQ(read_json(dir / "summary.json")["agents"], 3);
}

TEST(Grow, ARunIsNeverShortened) {
  const Task task = test::small_task();
  const Circuit tw = load_circuit("tw");
  test::TempDir dir;
  train(task, tw, options(2, 20, dir.path()));
  EXPECT_THAT(test::error_of([&] { train(task, tw, options(2, 10, dir.path(), true)); }),
              HasSubstr("has 20 iterations; 10 would cut it short"));
  EXPECT_THAT(test::error_of([&] { train(task, tw, options(1, 20, dir.path(), true)); }),
              HasSubstr("has 2 agents; 1 would cut it short"));
}

// Runs started before 2026-12-23 kept a finished "restarts" agent's result in its checkpoint
// in place of its search state: they resume, and grow in agents, but their agents cannot go on.
TEST(Grow, ARestartsRunFromBeforeExtensionsIsNotExtended) {
  const Task task = test::restarting_task();
  const Circuit tw = load_circuit("tw");
  test::TempDir dir;
  train(task, tw, options(2, 20, dir.path()));
  auto run = read_json(dir / "run.json");
  run.erase("extendable");
  std::ofstream(dir / "run.json") << run.dump(2);
  EXPECT_NO_THROW(train(task, tw, options(2, 20, dir.path(), true)));
  EXPECT_THAT(test::error_of([&] { train(task, tw, options(2, 40, dir.path(), true)); }),
              HasSubstr("cannot be extended; train anew from its best circuit"));
  EXPECT_NO_THROW(train(task, tw, options(3, 20, dir.path(), true)));
  EXPECT_FALSE(read_json(dir / "run.json").value("extendable", true));
}

TEST(RecordedRun, RestoresTheRunsTaskSettingsCircuitAndSize) {
  // Overrides of every kind of value: numbers, booleans, strings, indexed tables, a method.
  const std::vector<std::string> set{
      "search.method=paper",  "search.w.std_high=0.3",     "model.sensory_saturation=true",
      "sensory[2].bound=0.5", "motor[1].positive=\"REV\"", "motor[1].negative=\"FWD\"",
      "horizon=40",           "search.reevaluate=true",    "model.precision=float64"};
  const Task task = load_task("parking", set);
  Circuit circuit = load_task_circuit(task);
  auto theta = circuit.parameters();
  theta[3] += 0.123456789012345;  // a circuit of its own, to the last digit
  circuit.set_parameters(theta);
  test::TempDir dir;
  const auto first = train(task, circuit, options(2, 4, dir.path()));

  const RecordedRun r = read_recorded_run(dir.path());
  EXPECT_EQ(r.task_source, "parking");
  EXPECT_EQ(r.seed, 5u);
  EXPECT_EQ(r.agents, 2);
  EXPECT_EQ(r.iterations, 4);
  EXPECT_EQ(r.initial.parameters(), circuit.parameters());
  EXPECT_EQ(r.task.horizon, 40);
  EXPECT_EQ(r.task.search.method, SearchMethod::paper);
  EXPECT_EQ(r.task.motor[1].positive, "REV");
  TrainOptions o = options(r.agents, r.iterations, dir.path(), true);
  o.seed = r.seed;
  const auto resumed = train(r.task, r.initial, o);  // accepted: the very same run
  for (int a = 0; a < 2; ++a) expect_same_agent(resumed.agents[a], first.agents[a]);
}

// Runs from before the overrides were recorded: the task's settings alone restore them.
TEST(RecordedRun, RestoresARunThatRecordedOnlyItsSettings) {
  const std::vector<std::string> set = test::small_settings({"search.stall_limit=7"});
  const Task task = load_task("mountaincar-gym", set);
  test::TempDir dir;
  train(task, load_circuit("tw"), options(1, 3, dir.path()));
  auto run = read_json(dir / "run.json");
  run.erase("overrides");
  std::ofstream(dir / "run.json") << run.dump(2);
  const RecordedRun r = read_recorded_run(dir.path());
  EXPECT_EQ(r.task.search.stall_limit, 7);
  EXPECT_EQ(r.task.sensory[1].upper, 0.05);  // from `bound`, as the task file writes it
  EXPECT_NO_THROW(train(r.task, r.initial, options(1, 3, dir.path(), true)));
}

// A run of `task_name` with `set`, whose identity does not name `keys`, read back as a run from
// before the overrides were recorded; `dir` keeps it for a resume.
RecordedRun recorded_without(const char* task_name, const std::vector<std::string>& set,
                             std::initializer_list<const char*> keys, const fs::path& dir) {
  const Task task = load_task(task_name, set);
  train(task, load_task_circuit(task), options(1, 2, dir));
  auto run = read_json(dir / "run.json");
  for (const char* key : keys) EXPECT_FALSE(run["settings"].contains(key)) << key;
  run.erase("overrides");
  std::ofstream(dir / "run.json") << run.dump(2);
  return read_recorded_run(dir);
}

// Settings an identity names only when they are on (parking-4dof's finer steps, since
// 2026-12-23, and the step sizes' success rule, since 2026-12-24): a run recorded without them
// resumes with them off.
TEST(RecordedRun, ASettingTheRunDidNotNameIsOff) {
  test::TempDir dir;
  const RecordedRun r = recorded_without(
      "parking-4dof", {"search.refine_std_scale=1", "search.step_success_rate=0", "horizon=20"},
      {"search.refine_std_scale", "search.step_success_rate"}, dir.path());
  EXPECT_FALSE(r.task.search.refines());
  EXPECT_FALSE(r.task.search.adapts_steps());
  EXPECT_TRUE(load_task("parking-4dof").search.refines());
  EXPECT_TRUE(load_task("parking-4dof").search.adapts_steps());
  EXPECT_NO_THROW(train(r.task, r.initial, options(1, 2, dir.path(), true)));
}

// The same for a bounded return (invpend-v5's, since 2026-12-24).
TEST(RecordedRun, ARunWithoutABoundedReturnResumesWithout) {
  test::TempDir dir;
  const RecordedRun r = recorded_without("invpend-v5", {"objective.max_return=none", "horizon=20"},
                                         {"objective.max_return"}, dir.path());
  EXPECT_FALSE(std::isfinite(r.task.objective.max_return));
  EXPECT_EQ(load_task("invpend-v5").objective.max_return, 1000);
  EXPECT_NO_THROW(train(r.task, r.initial, options(1, 2, dir.path(), true)));
}

// And for the search's own estimate sizes (invpend-v5's, since the twenty-fourth session): a
// run recorded without them resumes on the objective's N and k.
TEST(RecordedRun, ARunWithoutEstimateSizesResumesOnTheObjectives) {
  test::TempDir dir;
  const RecordedRun r = recorded_without(
      "invpend-v5", {"search.estimate_rollouts=0", "search.estimate_filter=0", "horizon=20"},
      {"search.estimate_rollouts", "search.estimate_filter"}, dir.path());
  EXPECT_EQ(r.task.search_objective().rollouts, 20);
  EXPECT_EQ(load_task("invpend-v5").search_objective().rollouts, 10);
  EXPECT_EQ(load_task("invpend-v5").objective.rollouts, 20);
  EXPECT_NO_THROW(train(r.task, r.initial, options(1, 2, dir.path(), true)));
}

TEST(RecordedRun, NamesTheFileWhenTheRunCannotBeRead) {
  test::TempDir dir;
  EXPECT_THAT(test::error_of([&] { read_recorded_run(dir.path()); }),
              HasSubstr("holds no run to resume"));
  std::ofstream(dir / "run.json")
      << "{\"settings\": {}, \"task\": \"x\", \"task_source\": \"x.toml\"}";
  EXPECT_THAT(test::error_of([&] { read_recorded_run(dir.path()); }),
              HasSubstr("the run's task file x.toml is not found from here"));
  std::ofstream(dir / "run.json") << "[1, 2";
  EXPECT_THAT(test::error_of([&] { read_recorded_run(dir.path()); }),
              HasSubstr("run.json: not a valid run file"));
}

}  // namespace
}  // namespace ncp
