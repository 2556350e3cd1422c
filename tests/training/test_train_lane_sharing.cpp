// Agents whose rollouts share SIMD blocks (TrainOptions::lane_sharing, an EpisodeServer)
// give the results of agents trained one by one, whatever the threads; an error in a shared
// batch ends the run with that error instead of a hang.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <string>
#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/search.hpp"
#include "ncp/task.hpp"
#include "search/shared_batches.hpp"
#include "short_runs.hpp"
#include "test_support.hpp"

namespace ncp {
namespace {

TrainResult run(const Task& task, const Circuit& circuit, int agents, int iterations, int threads,
                bool share_lanes) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
  TrainOptions o;
  o.agents = agents;
  o.iterations = iterations;
  o.seed = 4;
  o.lane_sharing = share_lanes ? LaneSharing::always : LaneSharing::never;
  return train(task, circuit, o);
}

void expect_same(const TrainResult& a, const TrainResult& b) {
  ASSERT_EQ(a.agents.size(), b.agents.size());
  for (std::size_t i = 0; i < a.agents.size(); ++i) {
    SCOPED_TRACE("agent " + std::to_string(i));
    const auto& x = a.agents[i];
    const auto& y = b.agents[i];
    EXPECT_EQ(x.policy.parameters(), y.policy.parameters());
    EXPECT_EQ(x.final_mean, y.final_mean);
    EXPECT_EQ(x.final_std, y.final_std);
    EXPECT_EQ(x.average_over_training, y.average_over_training);
    EXPECT_EQ(x.environment_steps, y.environment_steps);
    EXPECT_EQ(x.estimates, y.estimates);
    EXPECT_EQ(x.rejected_early, y.rejected_early);
    EXPECT_EQ(x.restarts, y.restarts);
    EXPECT_EQ(x.first_success_steps, y.first_success_steps);
  }
}

TEST(LaneSharing, AgentsSharingBatchesGiveTheResultsOfAgentsAlone) {
  // A pendulum with restarts and early rejection, and parking, whose single episodes stop
  // where their returns fall below the current estimate.
  const std::vector<std::pair<Task, Circuit>> cases{
      {test::pendulum_task(), load_circuit("tw")},
      {load_task("parking",
                 std::vector<std::string>{"search.restart_patience=40", "search.eval_interval=20"}),
       load_circuit("parking")}};
  for (const auto& [task, circuit] : cases) {
    SCOPED_TRACE(task.name);
    const TrainResult alone = run(task, circuit, 5, 60, 2, false);
    for (const int threads : {1, 2}) {
      SCOPED_TRACE(std::to_string(threads) + " threads");
      expect_same(run(task, circuit, 5, 60, threads, true), alone);
    }
    EXPECT_GT(alone.agents[0].rejected_early + alone.agents[1].rejected_early, 0u);
  }
}

TEST(LaneSharing, AnErrorInASharedBatchEndsTheRunWithIt) {
  // The pendulum's rewards are positive: declaring them non-positive is caught in the episodes
  // of the first estimates, which all agents run together.
  const Task task = test::pendulum_task({"objective.nonpositive_rewards=true"});
  const auto message = test::error_of([&] { run(task, load_circuit("tw"), 4, 10, 2, true); });
  EXPECT_NE(message.find("objective.nonpositive_rewards is true, but step"), std::string::npos)
      << message;
}

// `auto` follows the task's search.lane_sharing where it has one, else shares when an
// estimate fills at most half a block (parking's one rollout, not the pendulum's 20 in AVX2's 8
// lanes).
TEST(LaneSharing, AutomaticFollowsTheTaskFile) {
  TrainOptions o;  // lane_sharing = automatic
  const auto shares = [&o](const char* name, std::vector<std::string> overrides = {}) {
    const Task task = load_task(name, overrides);
    return detail::shares_batches(task, Trainable(load_task_circuit(task)), o, 12, 2, Isa::avx2);
  };
  EXPECT_TRUE(shares("parking"));
  EXPECT_FALSE(shares("invpend-roboschool"));
  EXPECT_TRUE(shares("mountaincar-gym"));  // its task file says so
  EXPECT_FALSE(shares("mountaincar-gym", {"search.lane_sharing=false"}));
  EXPECT_FALSE(shares("parking", {"search.lane_sharing=false"}));
  EXPECT_TRUE(shares("invpend-roboschool", {"search.lane_sharing=true"}));
  EXPECT_FALSE(shares("mountaincar-gym", {"model.precision=float64"}));  // float32 only
  o.lane_sharing = LaneSharing::never;
  EXPECT_FALSE(shares("mountaincar-gym"));
  EXPECT_THROW(load_task("parking", std::vector<std::string>{"search.lane_sharing=3"}), Error);
}

}  // namespace
}  // namespace ncp
