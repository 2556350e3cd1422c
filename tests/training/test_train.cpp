// The trainer's search: it improves, restarts and logs its restarts, rejects early without
// changing the search, scores on common seeds, checks evaluations at the threshold, and
// reports Table 2's averages.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/environment.hpp"
#include "ncp/network.hpp"
#include "ncp/rollout.hpp"
#include "ncp/search.hpp"
#include "short_runs.hpp"
#include "test_support.hpp"

namespace ncp {
namespace {

using test::one_agent;
using test::pendulum_task;
using test::restarting_task;
using test::small_task;

TEST(Train, ImprovesTheObjectiveOnAShortRun) {
  const Task task = small_task();
  TrainOptions o = one_agent(60, {}, 5);
  RandomSearchAgent agent(task, load_circuit("tw"), {}, o.seed, 0);
  const double start = agent.state().objective;
  for (int i = 0; i < o.iterations; ++i) agent.iterate();
  EXPECT_GT(agent.state().objective, start);
}

// The parameters of an agent's first candidate that differs from its start, and the start.
std::pair<std::vector<double>, std::vector<double>> first_step(const Task& task) {
  std::vector<std::vector<double>> estimated;  // every estimate's and evaluation's parameters
  const RolloutRunner record = [&](const Evaluator& evaluator, std::span<const std::uint64_t> s,
                                   int, const RejectionBound&) {
    estimated.push_back(evaluator.circuit().parameters());
    return evaluator.episodes(s);
  };
  RandomSearchAgent agent(task, load_circuit("tw"), {}, 3, 0, record);
  const auto start = agent.state().theta;
  for (int i = 0; i < 5; ++i) agent.iterate();
  for (const auto& theta : estimated)
    if (theta != start) return {start, theta};
  ADD_FAILURE() << "no candidate moved";
  return {start, start};
}

// search.refine_*: once theta's estimate reaches refine_objective, every perturbation's std is
// scaled by refine_std_scale: the same draws, a step a quarter as long.
TEST(Train, RefinementScalesEveryStepOnceTheObjectiveReachesItsLevel) {
  const auto [start, plain] = first_step(restarting_task());
  const auto [fine_start, fine] = first_step(
      restarting_task({"search.refine_objective=-1e12", "search.refine_std_scale=0.25"}));
  ASSERT_EQ(fine_start, start);
  const auto bounds = Trainable(load_circuit("tw")).parameter_bounds();
  int scaled = 0;
  for (std::size_t i = 0; i < start.size(); ++i) {
    if (plain[i] == start[i]) {
      EXPECT_EQ(fine[i], start[i]) << i;
    } else if (plain[i] != bounds[i].lower && plain[i] != bounds[i].upper &&
               fine[i] != bounds[i].lower && fine[i] != bounds[i].upper) {
      EXPECT_NEAR(fine[i] - start[i], 0.25 * (plain[i] - start[i]), 1e-12) << i;
      ++scaled;
    }
  }
  EXPECT_GT(scaled, 0);
  // Below its level, and under method "paper", nothing changes.
  EXPECT_EQ(
      first_step(restarting_task({"search.refine_objective=1e12", "search.refine_std_scale=0.25"}))
          .second,
      plain);
  EXPECT_EQ(
      first_step(small_task({"search.refine_objective=-1e12", "search.refine_std_scale=0.25"}))
          .second,
      first_step(small_task()).second);
}

// search.step_success_rate (parking's task file: 0.05 within [0.25, 4]): the success rule's
// factor grows after every accepted candidate and shrinks after every rejected one.
TEST(Train, TheSuccessRuleScalesTheStepsUpAfterAnAcceptanceAndDownAfterARejection) {
  const Task task = load_task("parking");
  const auto& search = task.search;
  ASSERT_TRUE(search.adapts_steps());
  ASSERT_EQ(search.step_success_rate, 0.05);
  RandomSearchAgent agent(task, load_task_circuit(task), {}, 3, 0);
  int accepted = 0, rejected = 0;
  double lowest = 1, highest = 1;
  for (int i = 0; i < 300; ++i) {
    const double objective = agent.state().objective, scale = agent.state().step_scale;
    agent.iterate();  // parking re-estimates nothing and restarts after 1,500 iterations only
    const bool accepting = agent.state().objective > objective;
    (accepting ? accepted : rejected) += 1;
    const double expected =
        std::clamp(scale * std::exp(((accepting ? 1.0 : 0.0) - 0.05) / 0.95 / 4),
                   search.step_scale_min, search.step_scale_max);
    ASSERT_EQ(agent.state().step_scale, expected) << "iteration " << i;
    lowest = std::min(lowest, expected);
    highest = std::max(highest, expected);
  }
  EXPECT_GT(accepted, 0);
  EXPECT_GT(rejected, 0);
  EXPECT_LT(lowest, 1);
  EXPECT_GT(highest, 1);
  // Off (0) and under method "paper" it stays 1.
  for (const auto& set : {"search.step_success_rate=0", "search.method=paper"}) {
    const Task other = load_task("parking", std::vector<std::string>{set});
    RandomSearchAgent plain(other, load_task_circuit(other), {}, 3, 0);
    for (int i = 0; i < 50; ++i) plain.iterate();
    EXPECT_EQ(plain.state().step_scale, 1) << set;
  }
}

// The candidates of a run with the success rule are those of the run without it, every
// perturbation's length times the rule's factor, as long as both runs accepted the same ones.
TEST(Train, TheSuccessRuleScalesEveryPerturbationOfTheSameDraws) {
  struct Run {
    std::vector<std::vector<double>> thetas, candidates;
    std::vector<double> scales;
  };
  const auto follow = [](const Task& task) {
    Run run;
    std::vector<double> estimated;
    const RolloutRunner record = [&](const Evaluator& evaluator, std::span<const std::uint64_t> s,
                                     int, const RejectionBound&) {
      if (s.size() == 1 && estimated.empty()) estimated = evaluator.circuit().parameters();
      return evaluator.episodes(s);
    };
    RandomSearchAgent agent(task, load_task_circuit(task), {}, 3, 0, record);
    for (int i = 0; i < 40; ++i) {
      run.thetas.push_back(agent.state().theta);
      run.scales.push_back(agent.state().step_scale);
      estimated.clear();
      agent.iterate();
      run.candidates.push_back(estimated);
    }
    return run;
  };
  const Run adapted = follow(load_task("parking"));
  const Run plain =
      follow(load_task("parking", std::vector<std::string>{"search.step_success_rate=0"}));
  const auto bounds = Trainable(load_task_circuit(load_task("parking"))).parameter_bounds();
  int compared = 0;
  for (std::size_t i = 0; i < adapted.thetas.size() && adapted.thetas[i] == plain.thetas[i]; ++i) {
    const double scale = adapted.scales[i];
    const auto &theta = plain.thetas[i], &mine = adapted.candidates[i],
               &theirs = plain.candidates[i];
    for (std::size_t j = 0; j < theta.size(); ++j) {
      const bool clipped = theirs[j] == bounds[j].lower || theirs[j] == bounds[j].upper ||
                           mine[j] == bounds[j].lower || mine[j] == bounds[j].upper;
      if (clipped || theirs[j] == theta[j]) continue;
      EXPECT_NEAR(mine[j] - theta[j], scale * (theirs[j] - theta[j]), 1e-12) << i << " " << j;
      compared += scale != 1;
    }
  }
  EXPECT_GT(compared, 0);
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

// search.estimate_rollouts and estimate_filter size the estimates of "restarts" (N = 3, the
// worst k = 1), while evaluations and method "paper" keep the objective's (N = 6, k = 3).
TEST(Train, TheRestartsMethodSizesItsEstimatesAsTheTaskSays) {
  for (const auto method : {SearchMethod::restarts, SearchMethod::paper}) {
    const Task task =
        small_task({"search.early_rejection=false", "search.estimate_rollouts=3",
                    "search.estimate_filter=1", "search.method=" + std::string(to_string(method))});
    const bool sized = method == SearchMethod::restarts;
    EXPECT_EQ(task.search_objective().rollouts, sized ? 3 : 6);
    std::vector<std::size_t> sizes;
    double worst = 0;
    TrainOptions o = one_agent(12, {}, 3);
    o.runner = [&](const Evaluator& evaluator, std::span<const std::uint64_t> seeds, int,
                   const RejectionBound&) {
      auto results = evaluator.episodes(seeds);
      sizes.push_back(seeds.size());
      if (seeds.size() == (sized ? 3u : 6u)) {
        auto returns = training_returns(results);
        std::sort(returns.begin(), returns.end());
        worst += sized ? returns[0] : (returns[0] + returns[1] + returns[2]) / 3;
      }
      return results;
    };
    const auto result = train(task, load_circuit("tw"), o);
    const auto count = [&](std::size_t n) { return std::count(sizes.begin(), sizes.end(), n); };
    EXPECT_GE(count(sized ? 3 : 6), 13) << to_string(method);  // the start and every iteration
    EXPECT_EQ(count(sized ? 6 : 3), 0) << to_string(method);
    EXPECT_GE(count(4), 2) << to_string(method);  // the evaluations: search.eval_episodes
    EXPECT_NEAR(result.agents[0].average_objective_over_training,
                worst / static_cast<double>(count(sized ? 3 : 6)), 1e-12);
  }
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
  EXPECT_EQ(result.agents[0].policy.circuit().parameters(),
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

// The entries a restart changed: the symmetry breaking touches at most its counts' worth.
int changed_entries(const std::vector<double>& a, const std::vector<double>& b) {
  int changed = 0;
  for (std::size_t i = 0; i < a.size(); ++i) changed += a[i] != b[i];
  return changed;
}

// A restart starts from the task's circuit, or with restart_from_elite from the agent's best
// evaluated parameters so far, kicked by the same symmetry breaking.
TEST(Train, ARestartStartsFromTheCircuitOrFromTheElite) {
  for (const bool from_elite : {false, true}) {
    SCOPED_TRACE(from_elite ? "from the elite" : "from the circuit");
    const Task task = restarting_task(
        {from_elite ? "search.restart_from_elite=true" : "search.restart_from_elite=false"});
    int kick = 0;
    for (const auto& b : task.search.symmetry_breaking) kick += b.count;
    const Circuit tw = load_circuit("tw");
    // The circuit's parameters as the search holds them: within the search's bounds.
    std::vector<double> circuit_theta = tw.parameters();
    const auto layout = tw.parameter_layout();
    for (std::size_t i = 0; i < circuit_theta.size(); ++i)
      circuit_theta[i] =
          std::clamp(circuit_theta[i], layout[i].bounds.lower, layout[i].bounds.upper);
    RandomSearchAgent agent(task, tw, {}, 5, 0);
    int restarts_seen = 0;
    for (int i = 0; i < 80 && restarts_seen < 2; ++i) {
      agent.iterate();
      if (agent.state().restarts == restarts_seen) continue;
      // (The evaluation that caused the restart may have become the elite first.)
      const std::vector<double>& elite = agent.state().elite_theta;
      restarts_seen = agent.state().restarts;
      const auto& from = from_elite ? elite : circuit_theta;
      const int changed = changed_entries(agent.state().theta, from);
      EXPECT_GT(changed, 0) << "iteration " << i;
      EXPECT_LE(changed, kick) << "iteration " << i;
      // The other starting point is far: the elite has moved off the circuit by many entries.
      EXPECT_GT(changed_entries(agent.state().theta, from_elite ? circuit_theta : elite), kick)
          << "iteration " << i;
    }
    EXPECT_EQ(restarts_seen, 2);
  }
}

// Runs agent `agent` of each task side by side for 60 iterations and checks that they search
// alike: the same theta, estimate and counts at every iteration, the same evaluations, restarts
// and number of estimates. Returns their states at the end.
std::pair<AgentState, AgentState> search_side_by_side(const Task& first, const Task& second,
                                                      int agent) {
  RandomSearchAgent a(first, load_circuit("tw"), {}, 3, agent);
  RandomSearchAgent b(second, load_circuit("tw"), {}, 3, agent);
  for (int i = 0; i < 60; ++i) {
    a.iterate();
    b.iterate();
    const bool same = a.state().theta == b.state().theta &&
                      a.state().objective == b.state().objective &&
                      a.state().counts == b.state().counts;
    EXPECT_TRUE(same) << "agent " << agent << " iteration " << i;
    if (!same) break;
  }
  EXPECT_EQ(a.state().curve.size(), b.state().curve.size());
  for (std::size_t i = 0; i < std::min(a.state().curve.size(), b.state().curve.size()); ++i)
    EXPECT_EQ(a.state().curve[i].evaluation, b.state().curve[i].evaluation) << i;
  EXPECT_EQ(a.state().restarts, b.state().restarts);
  EXPECT_EQ(a.state().estimates, b.state().estimates);
  return {a.state(), b.state()};
}

TEST(Train, EarlyRejectionChangesNothingButTheStepsRun) {
  const Task on = pendulum_task();
  const Task off = pendulum_task({"search.early_rejection=false"});
  ASSERT_TRUE(on.search.rejects_early());
  ASSERT_FALSE(off.search.rejects_early());
  for (const int agent : {0, 1}) {
    const auto [a, b] = search_side_by_side(on, off, agent);
    EXPECT_GT(a.rejected_early, 0u) << "agent " << agent;
    EXPECT_EQ(b.rejected_early, 0u);
    EXPECT_LT(a.environment_steps, b.environment_steps);
  }
}

// The pendulum's training reward is at most 1.2 per step (1 and a centering bonus of at most
// 0.2), so with horizon 50 (short, so that the search comes near the bound) no return is above
// 60: an episode still running counts as 60, so fewer ended ones prove a rejection, and the
// search is the same.
TEST(Train, ABoundedReturnChangesNothingButTheStepsRun) {
  const Task on = pendulum_task({"horizon=50", "objective.max_return=60"});
  const Task off = pendulum_task({"horizon=50"});
  std::uint64_t steps_on = 0, steps_off = 0;
  for (const int agent : {0, 1}) {
    const auto [a, b] = search_side_by_side(on, off, agent);
    EXPECT_GE(a.rejected_early, b.rejected_early);
    EXPECT_LE(a.environment_steps, b.environment_steps) << "agent " << agent;
    steps_on += a.environment_steps;
    steps_off += b.environment_steps;
  }
  EXPECT_LT(steps_on, steps_off);
}

// Parking's rewards are never positive (objective.nonpositive_rewards): a candidate's episode
// stops once its running return is below the current estimate, and the search is the same.
TEST(Train, RejectingWithinAnEpisodeChangesNothingButTheStepsRun) {
  const Task on = load_task("parking", std::vector<std::string>{"search.restart_patience=40"});
  const Task off =
      load_task("parking", std::vector<std::string>{"search.restart_patience=40",
                                                    "objective.nonpositive_rewards=false"});
  ASSERT_TRUE(on.objective.nonpositive_rewards);
  const Network mlp =
      make_network(on, parse_network_spec("mlp:4"), make_environment(on.environment)->sizes());
  for (const Trainable& policy : {Trainable(load_circuit("parking")), Trainable(mlp)}) {
    SCOPED_TRACE(policy.describe());
    RandomSearchAgent a(on, policy, {}, 5, 0);
    RandomSearchAgent b(off, policy, {}, 5, 0);
    for (int i = 0; i < 150; ++i) {
      a.iterate();
      b.iterate();
      ASSERT_EQ(a.state().theta, b.state().theta) << "iteration " << i;
      ASSERT_EQ(a.state().objective, b.state().objective) << i;
    }
    EXPECT_EQ(a.state().restarts, b.state().restarts);
    EXPECT_GT(a.state().rejected_early, 0u);
    EXPECT_EQ(b.state().rejected_early, 0u);  // N = 1: no other episode can prove a rejection
    EXPECT_LT(a.state().environment_steps, b.state().environment_steps);
  }
}

// Common seeds: every estimate within a set uses the same episodes; a set serves more than
// stall_limit (5) iterations, then theta is scored on the next one.
TEST(Train, CommonSeedsScoreCandidatesOnTheEpisodesOfTheCurrentTheta) {
  const Task task = pendulum_task({"search.common_seeds=true", "search.early_rejection=false"});
  std::vector<std::vector<std::uint64_t>> seeds;  // of every objective estimate
  const RolloutRunner record = [&](const Evaluator& evaluator, std::span<const std::uint64_t> s,
                                   int, const RejectionBound&) {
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
  ASSERT_NE(agent.state().theta, first);                      // moves were taken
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

// The iterations at which agent 0 of a run in `dir` restarted (curve.csv).
std::vector<int> restart_iterations(const std::filesystem::path& dir) {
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
  return restarted_at;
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
  EXPECT_EQ(restart_iterations(dir.path()), (std::vector<int>{10, 25, 40, 55}));
}

// With a growth of 2 the windows are 10, 20, 40 and 80 iterations; each opens at the new run's
// first evaluation, 5 iterations after its restart.
TEST(Train, EachRestartLengthensTheNextWindowByTheGrowth) {
  const Task task =
      restarting_task({"search.restart_patience=10", "search.restart_patience_growth=2"});
  test::TempDir dir;
  const auto result = train(task, load_circuit("tw"), one_agent(120, dir.path()));
  EXPECT_EQ(result.agents[0].restarts, 3);
  EXPECT_EQ(restart_iterations(dir.path()), (std::vector<int>{10, 35, 80}));
  EXPECT_EQ(task.search.patience_after(3), 80);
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

// The stopping rule itself, followed evaluation by evaluation until the agent stops: it stops at
// the first evaluation at the threshold whose check (6 episodes, salt 2) is the best so far and
// two standard errors above the threshold, whose re-check (salt 3; 54 episodes where the check
// sits exactly at the threshold without spread) is too, and whose final evaluation (the task's
// success episodes, salt 1) meets the threshold. Counts the checks at the threshold that did not
// stop it, those of them the re-check refused (of as many episodes as the check, or of 54), and
// those the final evaluation refused.
struct StopsRefused {
  int checks = 0, by_recheck = 0, by_long_recheck = 0, by_final = 0;
};
StopsRefused follow_the_stopping_rule(const Task& task) {
  const double threshold = task.success.threshold;
  const auto above = [&](double mean, double spread, int n) {
    return mean - 2 * spread / std::sqrt(static_cast<double>(n)) >= threshold;
  };
  RandomSearchAgent agent(task, load_circuit("tw"), {}, 5, 0);
  double best = agent.state().elite_evaluation;  // iteration 0's
  StopsRefused refused;
  for (int i = 1; i <= 600 && !agent.state().stopped_solved; ++i) {
    agent.iterate();
    if (i % task.search.eval_interval != 0) continue;
    const double evaluation = agent.state().curve.back().evaluation;
    bool stop = false;
    if (evaluation >= threshold) {
      double spread = 0;
      const double score = agent.evaluate(6, 2, &spread);
      stop = score >= best && above(score, spread, 6);
      if (stop) {
        const int recheck = spread == 0 && score == threshold ? 54 : 6;
        double recheck_spread = 0;
        const double recheck_score = agent.evaluate(recheck, 3, &recheck_spread);
        stop = above(recheck_score, recheck_spread, recheck);
        (recheck == 6 ? refused.by_recheck : refused.by_long_recheck) += !stop;
      }
      if (stop) {
        stop = agent.evaluate(task.success.episodes, RandomSearchAgent::kFinalSalt) >= threshold;
        refused.by_final += !stop;
      }
      best = std::max(best, score);
      refused.checks += !stop;
    } else {
      best = std::max(best, evaluation);
    }
    EXPECT_EQ(agent.state().stopped_solved, stop) << "iteration " << i;
    if (agent.state().stopped_solved != stop) break;
  }
  EXPECT_TRUE(agent.state().stopped_solved);
  return refused;
}

TEST(Train, AnAgentStopsOnlyOnAnEliteCheckTwoStandardErrorsAboveTheThreshold) {
  const auto refused = follow_the_stopping_rule(
      pendulum_task({"success.threshold=60", "search.restart_patience=1000",
                     "search.confirm_episodes=6", "search.stop_when_solved=true"}));
  EXPECT_GT(refused.checks, 0);  // the margin mattered here
}

// The best of an agent's many checks is biased upwards: here a check of 70.5 +- 26.3 on 6
// episodes (49.1 two standard errors below) was the best so far, and its re-check on 6 others
// gave 33.5.
TEST(Train, AnAgentStopsOnlyIfAReCheckOnOtherEpisodesShowsTheMarginToo) {
  const auto refused = follow_the_stopping_rule(
      pendulum_task({"success.threshold=45", "search.restart_patience=1000",
                     "search.confirm_episodes=6", "search.stop_when_solved=true"}));
  EXPECT_GT(refused.by_recheck, 0);
}

// Where the threshold is the largest return (horizon 50, the environment's return 1 per step
// held), a check of 50 +- 0 shows no margin, so its re-check has 9 times as many episodes. Here
// the first such check was not borne out by the longer one, the second was.
TEST(Train, ACheckWithoutAMarginStopsOnlyOnALongerOneAtTheThresholdToo) {
  const auto refused = follow_the_stopping_rule(
      pendulum_task({"horizon=50", "success.threshold=50", "search.confirm_episodes=6",
                     "search.restart_patience=1000", "search.stop_when_solved=true"}));
  EXPECT_GT(refused.by_long_recheck, 0);
}

// Checks two standard errors above the threshold can still be followed by a final evaluation
// below it (the task's success episodes, 4 here): here one check and its re-check passed and the
// final evaluation did not, so the agent searched on; a stopped agent is a solved one.
TEST(Train, AnAgentStopsOnlyIfItsFinalEvaluationMeetsTheThresholdToo) {
  const auto refused = follow_the_stopping_rule(
      pendulum_task({"success.threshold=80", "search.restart_patience=1000",
                     "search.confirm_episodes=6", "search.stop_when_solved=true"}));
  EXPECT_GT(refused.by_final, 0);
}

// search.stop_when_solved: the agent stops at the first evaluation at the threshold whose check
// passes too, with the result a run of exactly that many iterations has; a resumed or extended
// run keeps it stopped; method "paper" refuses it.
TEST(Train, AnAgentStopsWhenSolvedWithTheResultOfARunThatLong) {
  const std::vector<std::string> set{"success.threshold=60", "search.restart_patience=1000",
                                     "search.confirm_episodes=6"};
  auto stopping = set;
  stopping.push_back("search.stop_when_solved=true");
  const Task task = pendulum_task(stopping);
  constexpr int kBudget = 300;
  test::TempDir dir;
  const auto stopped = train(task, load_circuit("tw"), one_agent(kBudget, dir / "run", 5));
  const auto& a = stopped.agents[0];
  ASSERT_TRUE(a.stopped_solved);
  EXPECT_TRUE(a.success);
  ASSERT_LT(a.iterations, kBudget);
  EXPECT_EQ(a.iterations % task.search.eval_interval, 0);
  // Here the evaluation at iteration 30 reached the threshold, its check on 6 more episodes did
  // not; the stop waits for one that does.
  EXPECT_LT(a.first_success_iteration, a.iterations);
  // The same search, run for exactly that long without the rule: the same result.
  const auto whole = train(pendulum_task(set), load_circuit("tw"), one_agent(a.iterations, {}, 5));
  EXPECT_FALSE(whole.agents[0].stopped_solved);
  EXPECT_EQ(a.policy.parameters(), whole.agents[0].policy.parameters());
  EXPECT_EQ(a.final_mean, whole.agents[0].final_mean);
  EXPECT_EQ(a.success, whole.agents[0].success);
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "run" / "summary.json"));
  EXPECT_EQ(summary["per_agent"][0]["stopped_solved"], true);
  EXPECT_EQ(summary["per_agent"][0]["iterations"], a.iterations);
  // Resumed, and extended: it stays where it stopped.
  auto again = one_agent(2 * kBudget, dir / "run", 5);
  again.resume = true;
  const auto extended = train(task, load_circuit("tw"), again);
  EXPECT_EQ(extended.agents[0].iterations, a.iterations);
  EXPECT_EQ(extended.agents[0].policy.parameters(), a.policy.parameters());
  const auto refused = test::error_of([] {
    pendulum_task({"search.method=paper", "search.stop_when_solved=true"});
  });
  EXPECT_NE(refused.find("'search.stop_when_solved' needs method \"restarts\""), std::string::npos)
      << refused;
}

}  // namespace
}  // namespace ncp
