// Early rejection (search.early_rejection): a candidate's episodes stop once the ended ones
// prove its rejection, with the same outcome however the episodes were run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/engine.hpp"
#include "ncp/environment.hpp"
#include "ncp/error.hpp"
#include "ncp/network.hpp"
#include "ncp/rollout.hpp"
#include "ncp/task.hpp"

namespace ncp {
namespace {

EpisodeResult ended(double training_return, int steps) {
  return {training_return, training_return, steps, true, false};
}

TEST(RejectionBound, StopsWhereTheEndedEpisodesProveTheRejection) {
  // filter 2: by step 20 the two ended episodes average 1.5 < 2, whatever the others return.
  std::vector<EpisodeResult> results{ended(10, 100), ended(2, 20), ended(3, 30), ended(50, 200),
                                     ended(1, 20)};
  ASSERT_TRUE(apply_rejection_bound(results, {2, 2.0}));
  for (int i : {0, 2, 3}) {
    EXPECT_TRUE(results[i].abandoned) << i;
    EXPECT_EQ(results[i].steps, 20) << i;
    EXPECT_EQ(results[i].training_return, 0) << i;
  }
  EXPECT_FALSE(results[1].abandoned);
  EXPECT_EQ(results[1].training_return, 2);
  EXPECT_FALSE(results[4].abandoned);
}

TEST(RejectionBound, LeavesEpisodesAloneWhenNothingIsProvedEarly) {
  const std::vector<EpisodeResult> all{ended(10, 100), ended(2, 20), ended(3, 30), ended(50, 200),
                                       ended(1, 20)};
  auto results = all;
  EXPECT_FALSE(apply_rejection_bound(results, {2, 1.5}));  // worst two: 1.5, not below
  EXPECT_FALSE(apply_rejection_bound(results, {}));        // no bound
  // Proved only when the last episode ends: the estimate is complete, nothing was saved.
  EXPECT_FALSE(apply_rejection_bound(results, {5, 100}));
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_FALSE(results[i].abandoned);
    EXPECT_EQ(results[i].steps, all[i].steps);
  }
}

TEST(RejectionBound, RefusesAbandonedEpisodesWithoutAProof) {
  std::vector<EpisodeResult> results{ended(10, 100), ended(2, 20)};
  results[0].abandoned = true;
  EXPECT_THROW(apply_rejection_bound(results, {1, 1.0}), Error);
}

TEST(RejectionBound, ABoundedReturnLetsFewerThanFilterEndedEpisodesProveIt) {
  // filter 3 of 5, every return at most 100: at step 8 the bound is (0 + 10 + 100) / 3 < 50.
  const std::vector<EpisodeResult> all{ended(0, 5), ended(10, 8), ended(90, 60), ended(95, 100),
                                       ended(100, 100)};
  RejectionBound bound{3, 50.0};
  bound.max_return = 100;
  bound.episodes = 5;
  auto results = all;
  ASSERT_TRUE(apply_rejection_bound(results, bound));
  EXPECT_FALSE(results[1].abandoned);
  for (int i : {2, 3, 4}) {
    EXPECT_TRUE(results[i].abandoned) << i;
    EXPECT_EQ(results[i].steps, 8) << i;
  }
  // Without the bound the three ended by step 60 prove it: (0 + 10 + 90) / 3.
  auto unbounded = all;
  ASSERT_TRUE(apply_rejection_bound(unbounded, {3, 50.0}));
  EXPECT_EQ(unbounded[3].steps, 60);
  // Just above the padded mean at step 8 (110 / 3) only step 60 proves it.
  bound.below = 110.0 / 3;
  results = all;
  ASSERT_TRUE(apply_rejection_bound(results, bound));
  EXPECT_EQ(results[3].steps, 60);
}

TEST(RejectionBound, AReturnAboveTheDeclaredBoundIsAnError) {
  const Task task = load_task("invpend-roboschool",
                              std::vector<std::string>{"horizon=300", "objective.max_return=5"});
  const Evaluator evaluator{task, load_circuit("tw")};
  for (const bool batched : {false, true}) {
    try {
      if (batched)
        (void)evaluator.episodes(episode_seeds(1, 3));
      else
        (void)evaluator.episode(1);
      FAIL() << "no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("objective.max_return is 5, but the episode with seed"),
                std::string::npos)
          << e.what();
    }
  }
  for (const char* bad : {"objective.max_return=nan", "objective.max_return=inf",
                          "objective.max_return=1e13", "objective.max_return=never"})
    EXPECT_THROW(load_task("invpend-roboschool", std::vector<std::string>{bad}), Error) << bad;
  EXPECT_FALSE(std::isfinite(
      load_task("invpend-roboschool", std::vector<std::string>{"objective.max_return=none"})
          .objective.max_return));
}

// What a task file declares is true of its trained circuit's episodes, the best ones there are.
TEST(RejectionBound, TheBuiltInTasksDeclareBoundsTheirTrainedCircuitsKeep) {
  int declared = 0;
  for (const auto& name : builtin_task_names()) {
    const Task task = load_task(name);
    if (!std::isfinite(task.objective.max_return)) continue;
    ++declared;
    const Evaluator evaluator{task, load_circuit_for_task(task, "trained")};
    for (const auto& r : evaluator.episodes(episode_seeds(5, 3))) {
      EXPECT_LE(r.training_return, task.objective.max_return) << name;
      EXPECT_GT(r.training_return, 0.5 * task.objective.max_return) << name;  // near it
    }
  }
  EXPECT_EQ(declared, 3);
}

EpisodeResult fell(double final_return, int steps, int fell_at, double return_then) {
  EpisodeResult r = ended(final_return, steps);
  r.fell_below_at = fell_at;
  r.return_when_fell = return_then;
  return r;
}

TEST(RejectionBound, EpisodesThatFellBelowTheBoundCountWhileStillRunning) {
  // N = k = 1: the running return fell below -3 at step 40, so the episode stops there.
  std::vector<EpisodeResult> one{fell(-4, 320, 40, -3.1)};
  ASSERT_TRUE(apply_rejection_bound(one, {1, -3.0, true}));
  EXPECT_TRUE(one[0].abandoned);
  EXPECT_EQ(one[0].steps, 40);
  // k = 2: one ended episode and, from step 30, one that fell: (-2 - 2.5) / 2 < -1.
  std::vector<EpisodeResult> two{ended(-2, 20), fell(-4, 300, 30, -2.5), ended(-0.5, 250)};
  ASSERT_TRUE(apply_rejection_bound(two, {2, -1.0, true}));
  EXPECT_FALSE(two[0].abandoned);
  EXPECT_TRUE(two[1].abandoned);
  EXPECT_TRUE(two[2].abandoned);
  EXPECT_EQ(two[1].steps, 30);
}

// Parking is deterministic and its rewards are never positive: every episode is the same, and
// its running return falls steadily once the rover moves.
TEST(RejectionBound, TheEngineStopsFallenEpisodesWhereTheFullEpisodesShowTheFall) {
  const Task task = load_task("parking");
  ASSERT_TRUE(task.objective.nonpositive_rewards);
  const Evaluator evaluator{task, load_circuit("parking")};
  const auto seeds = episode_seeds(3, 40);  // more than a SIMD block: two batches below
  const auto full = evaluator.episodes(seeds, best_isa(), 1);
  ASSERT_LT(full[0].training_return, 0);
  // Half the final return is crossed before the end.
  const RejectionBound bound{1, full[0].training_return / 2, true};
  auto cut_after = evaluator.episodes(seeds, best_isa(), 2, bound);  // two batches: no stop
  for (const auto& r : cut_after) {
    EXPECT_FALSE(r.abandoned);
    EXPECT_GT(r.fell_below_at, 0);
    EXPECT_LT(r.fell_below_at, r.steps);
    EXPECT_LT(r.return_when_fell, bound.below);
    EXPECT_GE(r.return_when_fell, r.training_return);
  }
  ASSERT_TRUE(apply_rejection_bound(cut_after, bound));
  for (const Isa isa : supported_isas()) {
    auto stopped = evaluator.episodes(seeds, isa, 1, bound);
    EXPECT_TRUE(std::all_of(stopped.begin(), stopped.end(),
                            [&](const auto& r) { return r.steps < full[0].steps; }));
    ASSERT_TRUE(apply_rejection_bound(stopped, bound));
    for (std::size_t i = 0; i < stopped.size(); ++i) {
      EXPECT_TRUE(stopped[i].abandoned) << to_string(isa) << i;
      EXPECT_EQ(stopped[i].steps, cut_after[i].steps) << to_string(isa) << i;
    }
  }
}

TEST(RejectionBound, ANetworksEpisodesShowTheirFallToo) {
  const Task task = load_task("parking");
  const Network mlp =
      make_network(task, parse_network_spec("mlp:4"), make_environment(task.environment)->sizes());
  const Evaluator evaluator{task, mlp};
  const auto seeds = episode_seeds(3, 2);
  const auto full = evaluator.episodes(seeds, best_isa(), 1);
  ASSERT_LT(full[0].training_return, 0);
  const RejectionBound bound{1, full[0].training_return / 2, true};
  auto results = evaluator.episodes(seeds, best_isa(), 1, bound);
  for (const auto& r : results) {  // filter 1: each stops where it fell, proving the rejection
    ASSERT_GT(r.fell_below_at, 0);
    EXPECT_TRUE(r.abandoned);
    EXPECT_EQ(r.steps, r.fell_below_at);
    EXPECT_LT(r.steps, full[0].steps);
  }
  ASSERT_TRUE(apply_rejection_bound(results, bound));
  EXPECT_TRUE(results[0].abandoned);
  EXPECT_EQ(results[0].steps, results[1].steps);
  // With filter 2 of 2 neither fall proves it alone: both run to their ends, then are cut.
  const RejectionBound both{2, full[0].training_return / 2, true};
  auto whole = evaluator.episodes(seeds, best_isa(), 1, both);
  EXPECT_EQ(whole[0].training_return, full[0].training_return);
  EXPECT_FALSE(whole[0].abandoned);
  ASSERT_TRUE(apply_rejection_bound(whole, both));
  EXPECT_EQ(whole[0].steps, results[0].steps);
}

TEST(RejectionBound, APositiveRewardOnATaskThatDeclaresNoneIsAnError) {
  const Task task = load_task("invpend-roboschool",
                              std::vector<std::string>{"objective.nonpositive_rewards=true"});
  const Evaluator evaluator{task, load_circuit("tw")};
  try {
    (void)evaluator.episode(1);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("objective.nonpositive_rewards is true, but step 1"),
              std::string::npos)
        << e.what();
  }
}

// The untrained circuit drops the pole after a few dozen steps, at times that differ by seed.
struct PendulumEpisodes {
  Task task = load_task("invpend-roboschool", std::vector<std::string>{"horizon=300"});
  Evaluator evaluator{task, load_circuit("tw")};
  std::vector<std::uint64_t> seeds = episode_seeds(17, 12);
};

TEST(RejectionBound, TheEngineStopsEarlyWithTheResultOfTheFullEpisodes) {
  PendulumEpisodes p;
  const auto full = p.evaluator.episodes(p.seeds, best_isa(), 1);
  // A bound just above the mean of the three episodes that end first.
  std::vector<EpisodeResult> by_end = full;
  std::sort(by_end.begin(), by_end.end(),
            [](const auto& a, const auto& b) { return a.steps < b.steps; });
  ASSERT_LT(by_end[2].steps, by_end.back().steps);  // they end at different times
  std::vector<double> first{by_end[0].training_return, by_end[1].training_return,
                            by_end[2].training_return};
  const RejectionBound bound{3, mean_of_worst(first, 3) + 1e-9};

  auto cut_after = full;
  ASSERT_TRUE(apply_rejection_bound(cut_after, bound));
  const auto steps = [](const std::vector<EpisodeResult>& r) {
    return std::accumulate(r.begin(), r.end(), 0,
                           [](int s, const EpisodeResult& e) { return s + e.steps; });
  };
  EXPECT_LT(steps(cut_after), steps(full));

  // Stopped in the engine (one batch), or run to the end on any kernel set and thread count.
  for (const Isa isa : supported_isas())
    for (const int workers : {1, 2}) {
      auto stopped = p.evaluator.episodes(p.seeds, isa, workers, bound);
      ASSERT_TRUE(apply_rejection_bound(stopped, bound));
      ASSERT_EQ(stopped.size(), cut_after.size());
      for (std::size_t i = 0; i < stopped.size(); ++i) {
        EXPECT_EQ(stopped[i].abandoned, cut_after[i].abandoned) << to_string(isa) << i;
        EXPECT_EQ(stopped[i].steps, cut_after[i].steps) << to_string(isa) << i;
        EXPECT_EQ(stopped[i].training_return, cut_after[i].training_return) << i;
        EXPECT_EQ(stopped[i].environment_return, cut_after[i].environment_return) << i;
      }
    }
}

// The pendulum's training reward is at most 1.2 per step (1 and a centering bonus of at most
// 0.2), so with horizon 300 no return is above 360: the first episode to end proves a
// rejection that without the bound needs `filter` of them.
TEST(RejectionBound, TheEngineStopsOnABoundedReturnWhereTheFullEpisodesProveIt) {
  PendulumEpisodes p;
  const auto full = p.evaluator.episodes(p.seeds, best_isa(), 1);
  const auto first = std::min_element(
      full.begin(), full.end(), [](const auto& a, const auto& b) { return a.steps < b.steps; });
  ASSERT_LT(first->steps, 300);
  std::vector<double> padded(p.seeds.size(), 360.0);
  padded[0] = first->training_return;
  RejectionBound bound{6, mean_of_worst(padded, 6) + 1e-9};
  bound.max_return = 360;
  bound.episodes = static_cast<int>(p.seeds.size());
  auto cut_after = full;
  ASSERT_TRUE(apply_rejection_bound(cut_after, bound));
  for (const auto& r : cut_after) EXPECT_LE(r.steps, first->steps);
  for (const Isa isa : supported_isas())
    for (const int workers : {1, 2}) {
      auto stopped = p.evaluator.episodes(p.seeds, isa, workers, bound);
      ASSERT_TRUE(apply_rejection_bound(stopped, bound));
      for (std::size_t i = 0; i < stopped.size(); ++i) {
        EXPECT_EQ(stopped[i].abandoned, cut_after[i].abandoned) << to_string(isa) << i;
        EXPECT_EQ(stopped[i].steps, cut_after[i].steps) << to_string(isa) << i;
        EXPECT_EQ(stopped[i].training_return, cut_after[i].training_return) << i;
      }
    }
  // The estimate of the full episodes is indeed below the bound.
  std::vector<double> returns;
  for (const auto& r : full) returns.push_back(r.training_return);
  EXPECT_LT(mean_of_worst(returns, 6), bound.below);
}

}  // namespace
}  // namespace ncp
