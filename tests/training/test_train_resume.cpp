// The trainer's reproducibility: the same result whatever the threads, a resumed run equal to
// an uninterrupted one, and checkpoints and settings checked before a run resumes.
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
#include <nlohmann/json.hpp>
#include <optional>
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

using test::one_agent;
using test::pendulum_task;
using test::restarting_task;
using test::small_task;

// The runs of these tests: 3 agents, 25 iterations, seed 11.
TrainOptions run_options(const std::filesystem::path& out = {}, bool resume = false) {
  TrainOptions o;
  o.agents = 3;
  o.iterations = 25;
  o.seed = 11;
  o.out_dir = out;
  o.resume = resume;
  return o;
}

TrainResult run(const Task& task, int threads, const std::filesystem::path& out = {},
                bool resume = false, const std::atomic<bool>* stop = nullptr) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  TrainOptions o = run_options(out, resume);
  o.stop = stop;
  return train(task, load_circuit("tw"), o);
}

void expect_same(const TrainResult& a, const TrainResult& b) {
  ASSERT_EQ(a.agents.size(), b.agents.size());
  for (std::size_t i = 0; i < a.agents.size(); ++i) {
    EXPECT_EQ(a.agents[i].policy.circuit().parameters(), b.agents[i].policy.circuit().parameters())
        << i;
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
    // restarts with the step sizes' success rule too, so that its scale is checkpointed, and
    // growing windows (derived from the restarts counted)
    return GetParam() == SearchMethod::paper
               ? small_task()
               : restarting_task(
                     {"search.step_success_rate=0.2", "search.restart_patience_growth=1.5"});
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
  TrainOptions o = run_options(dir.path(), true);
  o.stop = &later.flag;
  const auto middle = train(task, load_circuit("tw"), o, [&](const Progress& p) {
    if (p.iteration >= 12) later.flag = true;
  });
  EXPECT_TRUE(middle.interrupted);
  if (GetParam() == SearchMethod::restarts) {  // the rule's scale is in the checkpoint
    const auto checkpoint =
        nlohmann::json::parse(std::ifstream(dir / "agent-00" / "checkpoint.json"));
    EXPECT_TRUE(checkpoint.contains("step_scale"));
  }
  const auto finished = run(task, 1, dir.path(), true);
  EXPECT_FALSE(finished.interrupted);
  expect_same(reference, finished);
  // The saved circuit reproduces the recorded final evaluation.
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  EXPECT_EQ(summary["per_agent"].size(), 3u);
  const Circuit saved = load_circuit((dir / "agent-01" / "circuit.ncp").string());
  EXPECT_EQ(saved.parameters(), finished.agents[1].policy.circuit().parameters());
}

// A resumed run reports every checkpointed agent's state before any agent runs, marked queued
// (the progress display shows that state, marked "queued"), then each agent's own reports.
TEST(Train, AResumedRunReportsEveryCheckpointedAgentBeforeItRuns) {
  const Task task = small_task();
  test::TempDir dir;
  const auto done = run(task, 1, dir.path());
  std::vector<Progress> reports;
  const TrainOptions o = run_options(dir.path(), true);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
  const auto again =
      train(task, load_circuit("tw"), o, [&](const Progress& p) { reports.push_back(p); });
  expect_same(done, again);
  ASSERT_GT(reports.size(), 3u);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(reports[a].agent, a);
    EXPECT_TRUE(reports[a].queued) << a;
    EXPECT_EQ(reports[a].iteration, 25) << a;
    // the same state as the agent reports once its thread loads it
    const auto own = std::find_if(reports.begin() + 3, reports.end(),
                                  [a](const Progress& p) { return p.agent == a; });
    ASSERT_NE(own, reports.end()) << a;
    EXPECT_EQ(own->iteration, reports[a].iteration) << a;
    EXPECT_EQ(own->objective, reports[a].objective) << a;
  }
  for (std::size_t i = 3; i < reports.size(); ++i) EXPECT_FALSE(reports[i].queued) << i;
  // A stop on the first of those reports, before any agent ran: every agent's result is still
  // its checkpoint's.
  std::atomic<bool> stop{false};
  TrainOptions stopping = o;
  stopping.stop = &stop;
  const auto stopped =
      train(task, load_circuit("tw"), stopping, [&](const Progress&) { stop = true; });
  EXPECT_TRUE(stopped.interrupted);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(stopped.agents[a].iterations, 25) << a;
    EXPECT_EQ(stopped.agents[a].policy.circuit().parameters(),
              done.agents[a].policy.circuit().parameters())
        << a;
  }
}

// Checkpoints from a source of the caller's (MPI's rank 0 sends them): each is asked for once,
// and the agents are reported queued from the start as with files.
TEST(Train, ACheckpointSourceIsReadOncePerAgentAndItsAgentsReportedQueued) {
  const Task task = small_task();
  test::TempDir dir;
  const auto done = run(task, 1, dir.path());
  std::vector<int> asked;
  TrainOptions o = run_options(dir.path(), true);
  o.checkpoint_source = [&](int agent,
                            const std::filesystem::path& file) -> std::optional<std::string> {
    asked.push_back(agent);
    return read_text_file(file);
  };
  std::vector<Progress> reports;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
  const auto again =
      train(task, load_circuit("tw"), o, [&](const Progress& p) { reports.push_back(p); });
  expect_same(done, again);
  EXPECT_EQ(asked, (std::vector<int>{0, 1, 2}));
  ASSERT_GT(reports.size(), 3u);
  for (int a = 0; a < 3; ++a) {
    EXPECT_TRUE(reports[a].queued) << a;
    EXPECT_EQ(reports[a].iteration, 25) << a;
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
  TrainOptions o = run_options(dir.path());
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
  expect_refused(forged([](auto& j) { j["step_scale"] = 2.0; }),
                 "step_scale = 2 but the task's search.step_success_rate is off");
  expect_refused(forged([](auto& j) { j["stopped_solved"] = true; }),
                 "stopped_solved is set, but the run does not stop when solved");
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

// Checkpoints written before 2026-12-24 say "finished": true once the budget was spent; such
// an agent is extended like any other, not taken for one stopped solved.
TEST(Train, AnAgentAnOlderNcpMarkedFinishedIsExtended) {
  const Task task = small_task();
  test::TempDir dir;
  TrainOptions o = one_agent(20, dir.path(), 1);
  train(task, load_circuit("tw"), o);
  const auto file = dir / "agent-00" / "checkpoint.json";
  auto j = nlohmann::json::parse(read_text_file(file));
  j.erase("checksum");
  j.erase("stopped_solved");
  j["finished"] = true;
  j["checksum"] = forged_checksum(j);
  test::write_file(file, j.dump());
  o.iterations = 40;
  o.resume = true;
  const auto extended = train(task, load_circuit("tw"), o);
  const auto straight = train(task, load_circuit("tw"), one_agent(40, {}, 1));
  EXPECT_FALSE(extended.agents[0].stopped_solved);
  EXPECT_EQ(extended.agents[0].iterations, 40);
  EXPECT_EQ(extended.agents[0].policy.parameters(), straight.agents[0].policy.parameters());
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
