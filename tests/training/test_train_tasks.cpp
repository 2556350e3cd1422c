// Every task trains with `ncp train`: a short run of the real command improves the circuit.
// The agent's starting circuit (the task's circuit after the one-time symmetry breaking) and
// the trained one are evaluated on the same fresh episodes; the trained one must do better,
// and the agent's objective must have risen over the run.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "ncp/circuit_io.hpp"
#include "ncp/rollout.hpp"
#include "ncp/search.hpp"
#include "ncp/task.hpp"
#include "test_support.hpp"

namespace ncp {
namespace {

struct ShortRun {
  std::string task;
  std::vector<std::string> set;  // --set overrides: a small budget
  int iterations;
};

std::ostream& operator<<(std::ostream& os, const ShortRun& r) {
  return os << r.task;
}

const std::vector<std::string> kSmallBudget{"objective.rollouts=8", "objective.filter=8",
                                            "search.eval_interval=10", "search.eval_episodes=2",
                                            "success.episodes=4"};

std::vector<std::string> with(std::vector<std::string> extra) {
  extra.insert(extra.end(), kSmallBudget.begin(), kSmallBudget.end());
  return extra;
}

// The objective column of an agent's curve.csv, first and last row.
std::pair<double, double> first_and_last_objective(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  std::vector<double> objectives;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string iteration, objective;
    std::getline(fields, iteration, ',');
    std::getline(fields, objective, ',');
    objectives.push_back(std::stod(objective));
  }
  if (objectives.empty()) return {0, 0};
  return {objectives.front(), objectives.back()};
}

double mean_training_return(const Task& task, const Circuit& circuit) {
  const Evaluator evaluator(task, circuit);
  const auto results = evaluator.episodes(episode_seeds(3, 16));
  return summarize(training_returns(results)).mean;
}

class TrainTask : public ::testing::TestWithParam<ShortRun> {};

TEST_P(TrainTask, AShortRunImprovesTheCircuit) {
  const ShortRun& run = GetParam();
  constexpr int kSeed = 5;
  test::TempDir dir;
  std::string args = "train " + run.task + " --agents 1 --threads 1 --seed " +
                     std::to_string(kSeed) + " --iterations " + std::to_string(run.iterations) +
                     " --out " + (dir / "run").string();
  for (const auto& s : run.set) args += " --set " + s;
  const auto result = test::run_cli(args);
  ASSERT_EQ(result.exit_code, 0) << result.err;

  const auto [first, last] = first_and_last_objective(dir / "run" / "agent-00" / "curve.csv");
  EXPECT_GT(last, first) << "the objective did not rise";

  const Task task = load_task(run.task, run.set);
  const RandomSearchAgent start(task, load_task_circuit(task), {}, kSeed, 0);
  const Circuit trained = load_circuit((dir / "run" / "agent-00" / "circuit.ncp").string());
  const double before = mean_training_return(task, start.circuit());
  const double after = mean_training_return(task, trained);
  RecordProperty("before", std::to_string(before));
  RecordProperty("after", std::to_string(after));
  EXPECT_GT(after, before) << "on the same 16 fresh episodes";
}

INSTANTIATE_TEST_SUITE_P(
    EveryTask, TrainTask,
    ::testing::Values(ShortRun{"mountaincar-gym", with({"horizon=200"}), 30},
                      ShortRun{"invpend-roboschool", with({"horizon=200"}), 60},
                      ShortRun{"invpend-v5", with({"horizon=200"}), 60},
                      ShortRun{"mountaincar-rllab", with({"horizon=200"}), 100},
                      ShortRun{"mountaincar-rllab-goal", with({"horizon=200"}), 30},
                      ShortRun{"cartpole-rllab", with({"horizon=200"}), 60},
                      ShortRun{"parking", with({}), 30}, ShortRun{"parking-4dof", with({}), 30},
                      ShortRun{"halfcheetah", with({"horizon=100"}), 30}),
    [](const ::testing::TestParamInfo<ShortRun>& param) {
      std::string name = param.param.task;
      for (char& c : name)
        if (c == '-') c = '_';
      return name;
    });

}  // namespace
}  // namespace ncp
