// The trainer: Algorithm 1's rules, thread-count invariance, resume equivalence.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/rollout.hpp"
#include "ncp/search.hpp"
#include "test_support.hpp"

namespace ncp {
namespace {

// A small budget on the real mountain car: short episodes, few rollouts.
Task small_task() {
  const std::vector<std::string> set{"horizon=150",
                                     "objective.rollouts=6",
                                     "objective.filter=3",
                                     "search.eval_interval=10",
                                     "search.eval_episodes=4",
                                     "search.stall_limit=5",
                                     "success.episodes=8",
                                     "sensory[1].bound=0.05"};
  return load_task("mountaincar-gym", set);
}

TEST(ObjectiveEstimate, MeanOfTheWorstK) {
  const std::vector<double> returns{5, -1, 3, 10, 0};
  EXPECT_DOUBLE_EQ(mean_of_worst(returns, 5), 17.0 / 5);
  EXPECT_DOUBLE_EQ(mean_of_worst(returns, 2), -0.5);
  EXPECT_DOUBLE_EQ(mean_of_worst(returns, 1), -1);
  EXPECT_DOUBLE_EQ(mean_of_worst(returns, 3), 2.0 / 3);
}

TEST(RandomSearchAgent, FollowsTheCountRules) {
  const Task task = small_task();
  RandomSearchAgent agent(task, load_circuit("tw"), {}, 7, 0);
  const auto& s = agent.state();
  for (int k = 0; k < kParameterKinds; ++k) EXPECT_EQ(s.counts[k], task.search.schedule[k].start);
  EXPECT_NE(s.theta, load_circuit("tw").parameters());  // symmetry broken
  int accepted = 0, reevaluated = 0;
  for (int i = 0; i < 40; ++i) {
    const auto theta = s.theta;
    const auto counts = s.counts;
    agent.iterate();
    const bool accept = s.theta != theta;
    const bool reevaluate = !accept && s.stall == 0;
    accepted += accept;
    reevaluated += reevaluate;
    for (int k = 0; k < kParameterKinds; ++k) {
      const auto& sched = task.search.schedule[k];
      const int expected = accept       ? std::max(counts[k] - 1, sched.floor)
                           : reevaluate ? std::min(counts[k] + 1, sched.cap)
                                        : counts[k];
      EXPECT_EQ(s.counts[k], expected) << "iteration " << i << " kind " << k;
    }
    EXPECT_LE(s.stall, task.search.stall_limit);
  }
  EXPECT_GT(accepted, 0);
  EXPECT_GT(reevaluated, 0);
  const auto layout = load_circuit("tw").parameter_layout();
  for (std::size_t i = 0; i < layout.size(); ++i)
    EXPECT_TRUE(layout[i].bounds.contains(s.theta[i]));
  EXPECT_EQ(s.iteration, 40);
}

// An agent keeps its own copy of the task (it used to keep a reference: a dangling one when
// built from a temporary; ASan reports the use after free).
TEST(RandomSearchAgent, OutlivesTheTaskItWasMadeFrom) {
  RandomSearchAgent agent(small_task(), load_circuit("tw"), {}, 7, 0);
  RandomSearchAgent twin(small_task(), load_circuit("tw"), {}, 7, 0);
  for (int i = 0; i < 5; ++i) {
    agent.iterate();
    twin.iterate();
  }
  EXPECT_EQ(agent.state().theta, twin.state().theta);
  EXPECT_EQ(agent.state().iteration, 5);
  EXPECT_TRUE(std::isfinite(agent.evaluate(2, 1)));
}

TEST(Train, ImprovesTheObjectiveOnAShortRun) {
  const Task task = small_task();
  TrainOptions o;
  o.agents = 1;
  o.iterations = 60;
  o.seed = 5;
  RandomSearchAgent agent(task, load_circuit("tw"), {}, o.seed, 0);
  const double start = agent.state().objective;
  for (int i = 0; i < o.iterations; ++i) agent.iterate();
  EXPECT_GT(agent.state().objective, start);
}

TrainResult run(const Task& task, int threads, const std::filesystem::path& out = {},
                bool resume = false, const std::atomic<bool>* stop = nullptr) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  TrainOptions o;
  o.agents = 3;
  o.iterations = 25;
  o.seed = 11;
  o.out_dir = out;
  o.resume = resume;
  o.stop = stop;
  return train(task, load_circuit("tw"), o);
}

void expect_same(const TrainResult& a, const TrainResult& b) {
  ASSERT_EQ(a.agents.size(), b.agents.size());
  for (std::size_t i = 0; i < a.agents.size(); ++i) {
    EXPECT_EQ(a.agents[i].circuit.parameters(), b.agents[i].circuit.parameters()) << i;
    EXPECT_EQ(a.agents[i].final_mean, b.agents[i].final_mean) << i;
    EXPECT_EQ(a.agents[i].average_over_training, b.agents[i].average_over_training) << i;
    EXPECT_EQ(a.agents[i].environment_steps, b.agents[i].environment_steps) << i;
  }
}

TEST(Train, SameSeedSameResultWhateverTheThreads) {
  const Task task = small_task();
  const auto one = run(task, 1);
  const auto two = run(task, 2);
  const auto four = run(task, 4);
  expect_same(one, two);
  expect_same(one, four);
}

TEST(Train, ResumeAfterAnInterruptionEqualsAnUninterruptedRun) {
  const Task task = small_task();
  test::TempDir dir;
  const auto reference = run(task, 2);
  std::atomic<bool> stop{true};  // stops every agent before its first iteration
  const auto first = run(task, 2, dir.path(), false, &stop);
  EXPECT_TRUE(first.interrupted);
  EXPECT_FALSE(std::filesystem::exists(dir / "agent-00" / "checkpoint.json"));  // not started
  // Resume, interrupt again part way, then finish.
  struct Stopper {
    std::atomic<bool> flag{false};
  } later;
  TrainOptions o;
  o.agents = 3;
  o.iterations = 25;
  o.seed = 11;
  o.out_dir = dir.path();
  o.resume = true;
  o.stop = &later.flag;
  const auto middle = train(task, load_circuit("tw"), o, [&](const Progress& p) {
    if (p.iteration >= 12) later.flag = true;
  });
  EXPECT_TRUE(middle.interrupted);
  const auto finished = run(task, 1, dir.path(), true);
  EXPECT_FALSE(finished.interrupted);
  expect_same(reference, finished);
  // The saved circuit reproduces the recorded final evaluation.
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  EXPECT_EQ(summary["per_agent"].size(), 3u);
  const Circuit saved = load_circuit((dir / "agent-01" / "circuit.ncp").string());
  EXPECT_EQ(saved.parameters(), finished.agents[1].circuit.parameters());
}

TEST(Train, RefusesBadSettingsBeforeWork) {
  const Task task = small_task();
  test::TempDir dir;
  TrainOptions o;
  o.agents = 1;
  o.iterations = 1;
  o.out_dir = dir.path();
  train(task, load_circuit("tw"), o);
  EXPECT_THROW(train(task, load_circuit("tw"), o), Error);  // another run there, no --resume
  o.resume = true;
  o.seed = 99;
  EXPECT_THROW(train(task, load_circuit("tw"), o), Error);  // different seed
  TrainOptions fresh;
  fresh.out_dir = dir / "none";
  fresh.resume = true;
  EXPECT_THROW(train(task, load_circuit("tw"), fresh), Error);  // nothing to resume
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
  EXPECT_NE(again.err.find("holds another run"), std::string::npos) << again.err;
  const auto zero = test::run_cli(common + "--agents 0");
  EXPECT_NE(zero.exit_code, 0);
  const auto bad_k = test::run_cli("train mountaincar-gym --set objective.filter=21");
  EXPECT_NE(bad_k.exit_code, 0);
  EXPECT_NE(bad_k.err.find("cannot exceed"), std::string::npos) << bad_k.err;
  const auto unwritable = test::run_cli(common + "--iterations 1 --out /proc/ncp-run");
  EXPECT_NE(unwritable.exit_code, 0);
  EXPECT_NE(unwritable.err.find("cannot create directory"), std::string::npos) << unwritable.err;
}

}  // namespace
}  // namespace ncp
