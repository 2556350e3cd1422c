// The trainer: thread-count invariance, resume equivalence, restarts, checkpoints, Table 2's
// averages.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/rollout.hpp"
#include "ncp/search.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

using test::small_task;

// The same with method "restarts" and a patience so short that its runs restart often (the
// threshold is out of reach, so no run counts as solved).
Task restarting_task(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> set{"search.method=restarts", "search.restart_patience=5",
                               "search.eval_interval=5", "success.threshold=1e9"};
  set.insert(set.end(), extra.begin(), extra.end());
  return small_task(set);
}

// One agent for `iterations` iterations, writing to `out` (empty: nothing on disk).
TrainOptions one_agent(int iterations, const std::filesystem::path& out = {},
                       std::uint64_t seed = 1) {
  TrainOptions o;
  o.agents = 1;
  o.iterations = iterations;
  o.seed = seed;
  o.out_dir = out;
  return o;
}

TEST(Train, ImprovesTheObjectiveOnAShortRun) {
  const Task task = small_task();
  TrainOptions o = one_agent(60, {}, 5);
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
    EXPECT_EQ(a.agents[i].restarts, b.agents[i].restarts) << i;
  }
}

int total_restarts(const TrainResult& r) {
  int n = 0;
  for (const auto& a : r.agents) n += a.restarts;
  return n;
}

// Every search method keeps the trainer's guarantees.
class TrainMethod : public testing::TestWithParam<SearchMethod> {
 protected:
  static Task task() {
    return GetParam() == SearchMethod::paper ? small_task() : restarting_task();
  }
};
INSTANTIATE_TEST_SUITE_P(Each, TrainMethod,
                         testing::Values(SearchMethod::paper, SearchMethod::restarts),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

TEST_P(TrainMethod, SameSeedSameResultWhateverTheThreads) {
  const Task task = this->task();
  const auto one = run(task, 1);
  const auto two = run(task, 2);
  const auto four = run(task, 4);
  expect_same(one, two);
  expect_same(one, four);
  if (GetParam() == SearchMethod::restarts) {
    EXPECT_GT(total_restarts(one), 0);  // exercised
  }
}

TEST_P(TrainMethod, ResumeAfterAnInterruptionEqualsAnUninterruptedRun) {
  const Task task = this->task();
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

// Table 2's "average return over training" is, in the original, the running mean over every
// objective estimate of the plain mean of its N returns (search.md), not of the worst-k mean.
TEST(Train, TheTable2AverageIsTheRunningMeanOfThePlainMeans) {
  // N = 6, k = 3; evaluations of 4 and 8 episodes; every estimate counts
  const Task task = small_task({"search.early_rejection=false"});
  std::vector<std::vector<double>> estimates;  // the returns of every objective estimate
  TrainOptions o = one_agent(12, {}, 3);
  o.runner = [&](const Evaluator& evaluator, std::span<const std::uint64_t> seeds, int,
                 const RejectionBound&) {
    auto results = evaluator.episodes(seeds);
    if (seeds.size() == 6) estimates.push_back(training_returns(results));
    return results;
  };
  test::TempDir dir;
  o.out_dir = dir.path();
  const auto result = train(task, load_circuit("tw"), o);
  ASSERT_GE(estimates.size(), 13u);  // the start, one per iteration, re-estimates
  double plain = 0, worst = 0;
  for (const auto& returns : estimates) {
    double sum = 0;
    for (double r : returns) sum += r;
    plain += sum / static_cast<double>(returns.size());
    auto sorted = returns;
    std::sort(sorted.begin(), sorted.end());
    worst += (sorted[0] + sorted[1] + sorted[2]) / 3;
  }
  plain /= static_cast<double>(estimates.size());
  worst /= static_cast<double>(estimates.size());
  EXPECT_NEAR(result.agents[0].average_over_training, plain, 1e-12);
  EXPECT_NEAR(result.agents[0].average_objective_over_training, worst, 1e-12);
  EXPECT_GT(plain - worst, 1e-6);  // the two are different quantities here
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  EXPECT_EQ(summary["per_agent"][0]["average_over_training"].get<double>(),
            result.agents[0].average_over_training);
}

TEST(Train, RestartsHappenAndAreLoggedInTheCurve) {
  const Task task = restarting_task();
  test::TempDir dir;
  TrainOptions o = one_agent(60, dir.path(), 4);
  const auto result = train(task, load_circuit("tw"), o);
  const int restarts = result.agents[0].restarts;
  EXPECT_GT(restarts, 0);
  std::ifstream curve(dir / "agent-00" / "curve.csv");
  std::string line;
  std::getline(curve, line);
  EXPECT_TRUE(line.ends_with(",running_mean_return,restarts")) << line;
  int previous = 0, last = 0;
  while (std::getline(curve, line)) {
    last = std::stoi(line.substr(line.rfind(',') + 1));
    EXPECT_GE(last, previous);
    previous = last;
  }
  EXPECT_EQ(last, restarts);
  // The result is the best evaluated circuit of all the runs, not the last run's.
  const auto checkpoint =
      nlohmann::json::parse(std::ifstream(dir / "agent-00" / "checkpoint.json"));
  EXPECT_EQ(result.agents[0].circuit.parameters(),
            checkpoint["elite_theta"].get<std::vector<double>>());
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  EXPECT_EQ(summary["method"], "restarts");
  EXPECT_EQ(summary["per_agent"][0]["restarts"], restarts);
  // No agent succeeded: the successful agents' statistics are null, not 0 +- 0.
  EXPECT_EQ(summary["successful_agents"], 0);
  EXPECT_TRUE(summary["final_return"].is_null());
  EXPECT_TRUE(summary["average_return_over_training"].is_null());
  EXPECT_FALSE(result.final_return.has_value());
}

// A short pendulum search in which episodes end at different steps (the poles of poor
// candidates fall early), so that early rejection stops many estimates.
Task pendulum_task(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> set{"horizon=200",
                               "objective.rollouts=8",
                               "objective.filter=4",
                               "search.eval_interval=10",
                               "search.eval_episodes=4",
                               "search.stall_limit=5",
                               "success.episodes=4",
                               "search.method=restarts",
                               "search.restart_patience=20"};
  set.insert(set.end(), extra.begin(), extra.end());
  return load_task("invpend-roboschool", set);
}

TEST(Train, EarlyRejectionChangesNothingButTheStepsRun) {
  const Task on = pendulum_task();
  const Task off = pendulum_task({"search.early_rejection=false"});
  ASSERT_TRUE(on.search.rejects_early());
  ASSERT_FALSE(off.search.rejects_early());
  for (const int agent : {0, 1}) {
    RandomSearchAgent a(on, load_circuit("tw"), {}, 3, agent);
    RandomSearchAgent b(off, load_circuit("tw"), {}, 3, agent);
    for (int i = 0; i < 60; ++i) {
      a.iterate();
      b.iterate();
      ASSERT_EQ(a.state().theta, b.state().theta) << "agent " << agent << " iteration " << i;
      ASSERT_EQ(a.state().objective, b.state().objective) << i;
      ASSERT_EQ(a.state().counts, b.state().counts) << i;
    }
    ASSERT_EQ(a.state().curve.size(), b.state().curve.size());
    for (std::size_t i = 0; i < a.state().curve.size(); ++i)
      EXPECT_EQ(a.state().curve[i].evaluation, b.state().curve[i].evaluation) << i;
    EXPECT_EQ(a.state().restarts, b.state().restarts);
    EXPECT_EQ(a.state().estimates, b.state().estimates);
    EXPECT_GT(a.state().rejected_early, 0u) << "agent " << agent;
    EXPECT_EQ(b.state().rejected_early, 0u);
    EXPECT_LT(a.state().environment_steps, b.state().environment_steps);
  }
}

// The default method with both early rejection and common seeds at work.
TEST(Train, EarlyRejectionAndCommonSeedsKeepThreadInvarianceAndResume) {
  const Task task = pendulum_task();
  ASSERT_TRUE(task.search.rejects_early() && task.search.uses_common_seeds());
  const auto one = run(task, 1), two = run(task, 2);
  expect_same(one, two);
  std::uint64_t rejected = 0;
  for (const auto& a : one.agents) rejected += a.rejected_early;
  EXPECT_GT(rejected, 0u);
  test::TempDir dir;
  std::atomic<bool> stop{false};
  TrainOptions o;
  o.agents = 3;
  o.iterations = 25;
  o.seed = 11;
  o.out_dir = dir.path();
  o.stop = &stop;
  const auto first = train(task, load_circuit("tw"), o, [&](const Progress& p) {
    if (p.iteration >= 12) stop = true;
  });
  ASSERT_TRUE(first.interrupted);
  o.resume = true;
  o.stop = nullptr;
  expect_same(one, train(task, load_circuit("tw"), o));
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  EXPECT_EQ(summary["per_agent"][0]["rejected_early"].get<std::uint64_t>(),
            one.agents[0].rejected_early);
}

// Common seeds: every estimate within a set uses the same episodes; a set serves more than
// stall_limit (5) iterations, then theta is scored on the next one.
TEST(Train, CommonSeedsScoreCandidatesOnTheEpisodesOfTheCurrentTheta) {
  const Task task = pendulum_task({"search.common_seeds=true", "search.early_rejection=false"});
  std::vector<std::vector<std::uint64_t>> seeds;  // of every objective estimate
  const RolloutRunner record = [&](const Evaluator& evaluator,
                                   std::span<const std::uint64_t> s, int,
                                   const RejectionBound&) {
    if (s.size() == 8) seeds.emplace_back(s.begin(), s.end());
    return evaluator.episodes(s);
  };
  RandomSearchAgent agent(task, load_circuit("tw"), {}, 3, 0, record);
  for (int i = 0; i < 12; ++i) agent.iterate();
  // The start's estimate and 6 candidates on set 1 (a set ends once it served more than
  // stall_limit iterations, as a stall does); the 6th iteration's end opens set 2 with theta's
  // re-estimate, then 6 candidates, and so on.
  ASSERT_EQ(seeds.size(), 1u + 12u + 2u);
  for (std::size_t i = 1; i <= 6; ++i) EXPECT_EQ(seeds[i], seeds[0]) << i;
  EXPECT_NE(seeds[7], seeds[0]);
  for (std::size_t i = 8; i <= 13; ++i) EXPECT_EQ(seeds[i], seeds[7]) << i;
  EXPECT_NE(seeds[14], seeds[7]);
  EXPECT_EQ(agent.state().seed_set, 3u);
}

// Evaluations saturate (every pendulum episode of 10 steps holds the pole: 10 each), while
// theta keeps changing (the centring bonus of the objective): the result is the latest of the
// equally evaluated thetas, not the first.
TEST(Train, OfEquallyEvaluatedThetasTheResultIsTheLatest) {
  const Task task = pendulum_task({"horizon=10", "search.restart_patience=1000"});
  RandomSearchAgent agent(task, load_circuit("tw"), {}, 2, 0);
  const auto first = agent.state().theta;
  for (int i = 0; i < 100; ++i) agent.iterate();
  for (const auto& point : agent.state().curve) EXPECT_EQ(point.evaluation, 10.0);
  ASSERT_NE(agent.state().theta, first);  // moves were taken
  EXPECT_EQ(agent.state().elite_theta, agent.state().theta);  // evaluated at iteration 100
}

// An evaluation at the threshold is checked on search.confirm_episodes more episodes (salt 2,
// never the final evaluation's episodes), and the best check, not the saturated evaluation,
// picks the result; the search itself is the one without checks.
TEST(Train, EvaluationsAtTheThresholdAreCheckedAndTheBestCheckIsTheResult) {
  const std::vector<std::string> set{"success.threshold=60", "search.restart_patience=1000"};
  auto checked_set = set;
  checked_set.push_back("search.confirm_episodes=6");
  const Task checked = pendulum_task(checked_set);
  const Task unchecked = pendulum_task([&] {
    auto s = set;
    s.push_back("search.confirm_episodes=0");
    return s;
  }());
  ASSERT_EQ(pendulum_task(set).search.confirmation_episodes(4), 4);  // restarts: success.episodes
  RandomSearchAgent agent(checked, load_circuit("tw"), {}, 5, 0);
  RandomSearchAgent plain(unchecked, load_circuit("tw"), {}, 5, 0);
  double best = -std::numeric_limits<double>::infinity();
  std::vector<double> expected;
  int reached = 0, differing = 0;
  const auto follow = [&] {
    const double evaluation = agent.state().curve.back().evaluation;
    double score = evaluation;
    if (evaluation >= 60) {
      score = agent.evaluate(6, 2);
      ++reached;
      differing += score != evaluation;
    }
    if (score >= best) {
      best = score;
      expected = agent.state().theta;
    }
  };
  follow();
  for (int i = 1; i <= 150; ++i) {
    agent.iterate();
    plain.iterate();
    ASSERT_EQ(agent.state().theta, plain.state().theta) << i;
    if (i % checked.search.eval_interval == 0) follow();
  }
  ASSERT_GT(reached, 2);
  EXPECT_GT(differing, 0);
  EXPECT_EQ(agent.state().confirmations, reached);
  EXPECT_EQ(plain.state().confirmations, 0);
  EXPECT_EQ(agent.state().elite_evaluation, best);
  EXPECT_EQ(agent.state().elite_theta, expected);
}

// A restart with less than restart_patience iterations of the budget left could not show
// progress before the end; the run keeps crawling instead (the last evaluations of parking
// used to restart runs whose result was then never looked at again).
TEST(Train, NoRestartWithoutTimeForANewRunToShowProgress) {
  // Out of reach, so every window fails: runs restart at iterations 10, 25, 40, 55 and would
  // at 70, with 5 of the 75 left.
  const Task task = restarting_task({"search.restart_patience=10"});
  constexpr int kIterations = 75;
  test::TempDir dir;
  const auto result = train(task, load_circuit("tw"), one_agent(kIterations, dir.path()));
  EXPECT_EQ(result.agents[0].restarts, 4);
  std::ifstream curve(dir / "agent-00" / "curve.csv");
  std::string line;
  std::getline(curve, line);
  std::vector<int> restarted_at;
  int previous = 0;
  while (std::getline(curve, line)) {
    const int count = std::stoi(line.substr(line.rfind(',') + 1));
    if (count > previous) restarted_at.push_back(std::stoi(line.substr(0, line.find(','))));
    previous = count;
  }
  EXPECT_EQ(restarted_at, (std::vector<int>{10, 25, 40, 55}));
}

TEST(Train, ARunThatReachedTheThresholdIsNotRestarted) {
  const Task task = restarting_task({"success.threshold=-1e9"});
  TrainOptions o = one_agent(40);
  const auto result = train(task, load_circuit("tw"), o);
  EXPECT_EQ(result.agents[0].restarts, 0);
  EXPECT_EQ(result.agents[0].first_success_iteration, 0);
  ASSERT_TRUE(result.final_return.has_value());
  EXPECT_EQ(result.final_return->mean, result.agents[0].final_mean);
}

// The checksum train() writes (FNV-1a over the text without it), to forge valid-looking files.
std::string forged_checksum(const nlohmann::json& content) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const unsigned char c : content.dump()) hash = (hash ^ c) * 0x100000001b3ULL;
  return fmt::format("{:016x}", hash);
}

// A checkpoint is never trusted: damage is caught by its checksum, and a well-formed file
// with impossible values (which used to crash with SIGFPE, hang, or run on silently) is one
// clear error naming the file.
TEST(Train, ABadCheckpointIsOneClearErrorNamingTheFile) {
  const Task task = small_task();
  test::TempDir dir;
  TrainOptions o = one_agent(20, dir.path(), 1);
  train(task, load_circuit("tw"), o);
  o.resume = true;
  const auto file = dir / "agent-00" / "checkpoint.json";
  const std::string original = read_text_file(file);
  EXPECT_NO_THROW(train(task, load_circuit("tw"), o));  // the untouched file resumes
  const auto expect_refused = [&](const std::string& text, const std::string& expected) {
    test::write_file(file, text);
    const auto message = test::error_of([&] { train(task, load_circuit("tw"), o); });
    EXPECT_THAT(message, HasSubstr(file.string() + ": corrupt checkpoint"));
    EXPECT_THAT(message, HasSubstr(expected));
  };
  // One changed digit of theta, checksum left as it was.
  auto flipped = original;
  const auto digit = flipped.find_first_of("123456789", flipped.find("\"theta\""));
  flipped[digit] = flipped[digit] == '9' ? '8' : static_cast<char>(flipped[digit] + 1);
  expect_refused(flipped, "checksum mismatch");
  const auto forged = [&](const std::function<void(nlohmann::json&)>& edit) {
    auto j = nlohmann::json::parse(original);
    j.erase("checksum");
    edit(j);
    j["checksum"] = forged_checksum(j);
    return j.dump();
  };
  expect_refused(forged([](auto& j) { j["counts"] = {-1, -1, -1, -1, -1}; }), "counts[0] = -1");
  expect_refused(forged([](auto& j) { j["counts"][0] = 2000000000; }), "counts[0] = 2000000000");
  expect_refused(forged([](auto& j) { j["theta"][0] = 1e6; }), "theta[0] = 1000000 is outside");
  expect_refused(forged([](auto& j) { j["iteration"] = -500; }), "iteration = -500 is outside");
  expect_refused(forged([](auto& j) { j["iteration"] = 99999; }), "iteration = 99999 is outside");
  expect_refused(forged([](auto& j) { j["agent"] = 7; }), "belongs to agent 7");
  expect_refused(forged([](auto& j) { j["random"]["words"] = {0, 0, 0, 0}; }), "all zero");
  expect_refused(forged([](auto& j) { j["elite_theta"] = {1.0}; }), "elite_theta has 1 parameters");
  expect_refused(forged([](auto& j) { j["version"] = 1; }), "checkpoint version 1 was written");
  // Values of the wrong JSON type: a double 1e300 read as an int was undefined behaviour, a
  // sixth count or a shorter curve point was dropped or read past.
  expect_refused(forged([](auto& j) { j["agent"] = 1e300; }), "agent must be an integer");
  expect_refused(forged([](auto& j) { j["version"] = 2.5e300; }), "checkpoint version 2.5e+300");
  expect_refused(forged([](auto& j) { j["iteration"] = "5"; }), "iteration must be an integer");
  expect_refused(forged([](auto& j) { j["counts"].push_back(1); }), "counts has 6 entries");
  expect_refused(forged([](auto& j) { j["stall"] = -3; }), "stall = -3 is outside");
  expect_refused(forged([](auto& j) { j["random"]["words"][0] = -1; }),
                 "random.words must be an unsigned integer");
  expect_refused(forged([](auto& j) { j["elapsed_seconds"] = -1.0; }), "elapsed_seconds");
  expect_refused(forged([](auto& j) { j["objective"] = nullptr; }), "objective must be a number");
  expect_refused(forged([](auto& j) { j["curve"][0] = {1, 2}; }), "curve[0] must be an array");
  expect_refused(forged([](auto& j) { j["curve"][0][0] = 1000000000; }),
                 "curve[0][0] = 1000000000");
  expect_refused(forged([](auto& j) { j["theta"][0] = nullptr; }), "theta[0] must be a number");
  expect_refused(forged([](auto& j) { j.erase("stall"); }), "missing 'stall'");
  auto old = nlohmann::json::parse(original);  // an older ncp's file: no checksum, version 1
  old.erase("checksum");
  old["version"] = 1;
  expect_refused(old.dump(), "checkpoint version 1 was written");
  EXPECT_FALSE(std::filesystem::exists(dir / "agent-07"));  // nothing written for a stray agent
}

// A run started before the float32 engine (its run.json names no precision) ran in float64: it
// resumes with model.precision = float64 and is refused, naming the setting, without it.
TEST(Train, ARunFromBeforeThePrecisionSettingResumesInFloat64) {
  test::TempDir dir;
  TrainOptions o = one_agent(10, dir.path(), 1);
  train(small_task({"model.precision=float64"}), load_circuit("tw"), o);
  auto run = nlohmann::json::parse(read_text_file(dir / "run.json"));
  run["settings"].erase("model.precision");
  test::write_file(dir / "run.json", run.dump(2));
  o.resume = true;
  EXPECT_NO_THROW(train(small_task({"model.precision=float64"}), load_circuit("tw"), o));
  EXPECT_THAT(test::error_of([&] { train(small_task(), load_circuit("tw"), o); }),
              HasSubstr("model.precision (\"float64\" then, \"float32\" now)"));
}

// The same for early rejection: a "restarts" run made before it ran every episode to its end.
TEST(Train, ARunFromBeforeEarlyRejectionResumesWithoutIt) {
  test::TempDir dir;
  TrainOptions o = one_agent(10, dir.path(), 1);
  const Task before = restarting_task({"search.early_rejection=false"});
  train(before, load_circuit("tw"), o);
  auto run = nlohmann::json::parse(read_text_file(dir / "run.json"));
  run["settings"].erase("search.early_rejection");
  test::write_file(dir / "run.json", run.dump(2));
  // ... and its checkpoints did not count estimates rejected early.
  const auto file = dir / "agent-00" / "checkpoint.json";
  auto checkpoint = nlohmann::json::parse(read_text_file(file));
  checkpoint.erase("rejected_early");
  checkpoint.erase("checksum");
  checkpoint["checksum"] = forged_checksum(checkpoint);
  test::write_file(file, checkpoint.dump());
  o.resume = true;
  EXPECT_THAT(test::error_of([&] { train(restarting_task(), load_circuit("tw"), o); }),
              HasSubstr("search.early_rejection (false then, true now)"));
  EXPECT_NO_THROW(train(before, load_circuit("tw"), o));
}

TEST(Train, RefusesBadSettingsBeforeWork) {
  const Task task = small_task();
  test::TempDir dir;
  TrainOptions o = one_agent(1, dir.path(), 1);
  train(task, load_circuit("tw"), o);
  EXPECT_THROW(train(task, load_circuit("tw"), o), Error);  // another run there, no --resume
  o.resume = true;
  o.seed = 99;
  EXPECT_THROW(train(task, load_circuit("tw"), o), Error);  // different seed
  o.seed = 1;
  const Task other_method = small_task({"search.method=restarts"});
  EXPECT_THAT(test::error_of([&] { train(other_method, load_circuit("tw"), o); }),
              HasSubstr("method"));
  // Any resolved setting counts, not only the few that run.json used to record; each differing
  // key is named (issue: a resume with another horizon and dt ran on silently).
  const Task changed = small_task({"horizon=100", "model.dt=0.02"});
  const auto message = test::error_of([&] { train(changed, load_circuit("tw"), o); });
  EXPECT_THAT(message, HasSubstr("horizon (150 then, 100 now)"));
  EXPECT_THAT(message, HasSubstr("model.dt (0.01 then, 0.02 now)"));
  EXPECT_NO_THROW(train(task, load_circuit("tw"), o));  // the same settings resume
  TrainOptions fresh;
  fresh.out_dir = dir / "none";
  fresh.resume = true;
  EXPECT_THROW(train(task, load_circuit("tw"), fresh), Error);  // nothing to resume
}

}  // namespace
}  // namespace ncp
