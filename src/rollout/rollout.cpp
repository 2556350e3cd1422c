#include "ncp/rollout.hpp"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <numeric>

#include <fmt/format.h>

#include "ncp/engine.hpp"
#include "ncp/error.hpp"
#include "ncp/random.hpp"

namespace ncp {
namespace {

// What an environment gives and the policy answers, checked once per step (a few values, never
// per neuron): a nan or inf observation, reward or action is an error naming the step, not a
// finite-looking return.
void require_finite(std::span<const double> values, std::string_view what, const Environment& env,
                    std::uint64_t seed, int step) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i])) [[unlikely]]
      throw Error(
          fmt::format("{}: step {} of the episode with seed {}: {}[{}] is {}, not a finite "
                      "number",
                      env.name(), step, seed, what, i, values[i]));
}

void require_finite_reward(double reward, const Environment& env, std::uint64_t seed, int step) {
  if (!std::isfinite(reward)) [[unlikely]]
    throw Error(fmt::format(
        "{}: step {} of the episode with seed {}: the reward is {}, not a finite number",
        env.name(), step, seed, reward));
}

double shaping_bonus(const ShapingSpec& shaping, double reward, std::span<const double> obs) {
  if (shaping.kind != ShapingSpec::Kind::centering_bonus || !(reward > 0)) return 0;
  return shaping.scale * (1.0 - std::abs(obs[shaping.observation]));
}

// The rules of an episode, whichever loop steps it (the single episode or a lane of the
// batch): what the environment returned is checked, the shaping bonus added, both returns and
// the step count kept, and the episode ends on termination, truncation or the horizon.
class EpisodeRules {
 public:
  explicit EpisodeRules(const Task& task) : task_(task) {}

  // The action about to be taken at the next step; a nan or inf is an error naming it.
  void check_action(std::span<const double> action, const Environment& env, std::uint64_t seed,
                    const EpisodeResult& result) const {
    require_finite(action, "action", env, seed, result.steps + 1);
  }
  // Books the step that gave `outcome` and `observation`; returns the shaped reward.
  double book(const StepResult& outcome, std::span<const double> observation,
              const Environment& env, std::uint64_t seed, EpisodeResult& result) const {
    const int step = result.steps + 1;
    require_finite(observation, "observation", env, seed, step);
    require_finite_reward(outcome.reward, env, seed, step);
    const double training_reward =
        outcome.reward + shaping_bonus(task_.shaping, outcome.reward, observation);
    if (task_.objective.nonpositive_rewards && training_reward > 0)
      throw Error(fmt::format(
          "task {}: objective.nonpositive_rewards is true, but step {} of the episode with seed "
          "{} ({}) gave the training reward {}",
          task_.name, step, seed, env.name(), training_reward));
    result.steps = step;
    result.environment_return += outcome.reward;
    result.training_return += training_reward;
    if (outcome.terminated || outcome.truncated) result.terminated = outcome.terminated;
    return training_reward;
  }
  bool ended(const StepResult& outcome, const EpisodeResult& result) const {
    return outcome.terminated || outcome.truncated || result.steps >= task_.horizon;
  }

 private:
  const Task& task_;
};

}  // namespace

ReturnStats summarize(std::span<const double> values) {
  ReturnStats s;
  if (values.empty()) return s;
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  double squares = 0;
  for (double v : values) squares += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(squares / static_cast<double>(values.size()));
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  s.min = *lo;
  s.max = *hi;
  return s;
}

double mean_of_worst(std::span<const double> values, int k) {
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  const auto n = std::clamp<std::size_t>(static_cast<std::size_t>(k), 1, sorted.size());
  return std::accumulate(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n), 0.0) /
         static_cast<double>(n);
}

namespace {

bool proves_rejection(std::span<const double> known, const RejectionBound& bound) {
  return bound.active() && known.size() >= static_cast<std::size_t>(bound.filter) &&
         mean_of_worst(known, bound.filter) < bound.below;
}

// Keeps the step at which a running return first fell below the bound (it can only fall).
void track_fall(EpisodeResult& result, const RejectionBound& bound) {
  if (!bound.tracks_falls() || result.fell_below_at > 0 || !(result.training_return < bound.below))
    return;
  result.fell_below_at = result.steps;
  result.return_when_fell = result.training_return;
}

// Upper bounds of the final returns known at step `step`: the returns of the episodes ended
// by then, the running returns of those that had fallen below the bound.
std::vector<double> known_at(std::span<const EpisodeResult> results, int step) {
  std::vector<double> known;
  for (const auto& r : results) {
    if (!r.abandoned && r.steps <= step)
      known.push_back(r.training_return);
    else if (r.fell_below_at > 0 && r.fell_below_at <= step)
      known.push_back(r.return_when_fell);
  }
  return known;
}

}  // namespace

bool apply_rejection_bound(std::span<EpisodeResult> results, const RejectionBound& bound) {
  if (!bound.active()) return false;
  // What is known changes only where an episode ends or falls below the bound.
  std::vector<int> events;
  for (const auto& r : results) {
    if (!r.abandoned) events.push_back(r.steps);
    if (r.fell_below_at > 0) events.push_back(r.fell_below_at);
  }
  std::sort(events.begin(), events.end());
  events.erase(std::unique(events.begin(), events.end()), events.end());
  int stop = -1;
  for (const int step : events) {
    if (proves_rejection(known_at(results, step), bound)) {
      stop = step;
      break;
    }
  }
  const bool any_abandoned =
      std::any_of(results.begin(), results.end(), [](const auto& r) { return r.abandoned; });
  if (stop < 0 && any_abandoned)
    throw Error("episodes were abandoned although their returns do not prove a rejection");
  // Proved only when the last episode ended, the estimate is complete: nothing was saved.
  const auto cut = [stop](const EpisodeResult& r) { return r.abandoned || r.steps > stop; };
  if (stop < 0 || std::none_of(results.begin(), results.end(), cut)) return false;
  for (auto& r : results)
    if (cut(r)) r = EpisodeResult{0, 0, stop, false, true};
  return true;
}

Evaluator::Evaluator(const Task& task, const Trainable& policy, EnvironmentFactory factory)
    : Evaluator(task, policy,
                std::make_shared<EnvironmentPool>(
                    factory ? std::move(factory) : environment_factory(task.environment))) {}

Evaluator::Evaluator(const Task& task, const Trainable& policy,
                     std::shared_ptr<EnvironmentPool> pool)
    : task_(task), pool_(std::move(pool)), sizes_(pool_->borrow()->sizes()) {
  if (policy.is_network()) {
    network_ = std::make_shared<const NetworkPolicy>(task, policy.network(), sizes_);
    return;
  }
  circuit_ = policy.circuit();
  interface_ = std::make_shared<const Interface>(make_interface(task, circuit_, sizes_));
  compiled_ =
      std::make_shared<const CompiledCircuit>(circuit_, interface_->clamped_neurons(), task.solver);
}

const Interface& Evaluator::interface() const {
  if (!interface_)
    throw Error(
        fmt::format("task {}: a network policy has no sensory and motor neurons", task_.name));
  return *interface_;
}

namespace {

// The episode loop shared by the reference and the single-rollout fast path. `Stepper` is
// ncp::Policy, ncp::RealtimePolicy or ncp::NetworkPolicy.
template <class Stepper>
EpisodeResult run_episode(const Task& task, EnvironmentPool& pool, Stepper& policy,
                          std::uint64_t seed, const StepObserver& observer,
                          const RejectionBound& bound = {}) {
  const auto env = pool.borrow();
  std::vector<double> observation(env->observation_size()), previous(observation.size());
  std::vector<double> action(env->action_size());
  env->reset(seed, observation);
  require_finite(observation, "observation", *env, seed, 0);
  policy.reset();  // and, when the task has it, the warm-up step on this first observation
  const EpisodeRules rules(task);
  EpisodeResult result;
  if (task.horizon <= 0) return result;
  for (;;) {
    policy.step(observation, action);
    rules.check_action(action, *env, seed, result);
    if (observer) previous = observation;
    const auto outcome = env->step(action, observation);
    const double training_reward = rules.book(outcome, observation, *env, seed, result);
    track_fall(result, bound);
    if (observer)
      observer(
          {result.steps, previous, action, outcome.reward, training_reward, policy.potentials()});
    if (rules.ended(outcome, result)) return result;
    // With filter 1 an episode that fell below the bound proves the rejection on its own.
    if (bound.filter == 1 && result.fell_below_at > 0) {
      result.abandoned = true;
      return result;
    }
  }
}

// One policy's episodes in a batch: what runs them, their seeds, results and bound.
struct BatchShare {
  const Task* task;
  EnvironmentPool* pool;
  const Interface* interface;
  const CompiledCircuit* compiled;
  std::span<const std::uint64_t> seeds;
  std::span<EpisodeResult> results;
  RejectionBound bound;
};

// The episodes a worker takes, in order: (share, episode) pairs behind one atomic counter,
// which workers of one share's episodes have in common.
class EpisodeQueue {
 public:
  explicit EpisodeQueue(std::span<const BatchShare> shares) {
    for (const auto& share : shares) {
      first_.push_back(total_);
      total_ += share.seeds.size();
    }
  }
  // The next (share, episode), or false when none is left.
  bool pop(std::size_t& share, std::size_t& episode) {
    const std::size_t i = next_.fetch_add(1, std::memory_order_relaxed);
    if (i >= total_) return false;
    share = static_cast<std::size_t>(std::upper_bound(first_.begin(), first_.end(), i) -
                                     first_.begin()) -
            1;
    episode = i - first_[share];
    return true;
  }
  std::size_t size() const { return total_; }

 private:
  std::vector<std::size_t> first_;  // of each share
  std::size_t total_ = 0;
  std::atomic<std::size_t> next_{0};
};

// One worker of episodes(): a batch of SIMD lanes, each running one episode of one of the
// shares (policies of one structure: with several, each lane holds its policy's circuit,
// LaneCircuits::per_lane). Episodes are taken from a queue, possibly shared with other
// workers; a lane whose episode ends takes the next one, or, when the queue is empty, the last
// running lane moves into it so that the running lanes stay packed and finished ones cost
// nothing. Every episode's result depends only on its policy and seed, so neither the split
// between workers nor the lane it ran in matters.
class BatchWorker {
 public:
  BatchWorker(std::span<const BatchShare> shares, Isa isa, int lanes)
      : shares_(shares),
        batch_(*shares.front().compiled, lanes, isa,
               shares.size() > 1 ? LaneCircuits::per_lane : LaneCircuits::shared),
        lanes_(static_cast<std::size_t>(lanes)),
        circuit_of_(static_cast<std::size_t>(lanes), kNoCircuit),
        ended_(shares.size()),
        clamp_(shares.front().interface->clamped_neurons().size()),
        potentials_(static_cast<std::size_t>(shares.front().compiled->size())) {
    for (const auto& share : shares) rules_.emplace_back(*share.task);
  }
  ~BatchWorker() {
    for (auto& lane : lanes_)
      if (lane.env) lane.pool->release(std::move(lane.env));
  }
  BatchWorker(const BatchWorker&) = delete;
  BatchWorker& operator=(const BatchWorker&) = delete;

  // Runs episodes from `queue`, at most `quota` at a time. With `stop_early` (every episode of
  // every share starts at once) a share's running episodes stop once the ones that ended, or
  // fell below its bound, prove its rejection.
  void run(EpisodeQueue& queue, int quota, bool stop_early) {
    while (active_ < quota && start(active_, queue)) ++active_;
    while (active_ > 0) {
      for (int lane = 0; lane < active_; ++lane) {
        shares_[lanes_[lane].share].interface->encode(lanes_[lane].observation, clamp_);
        batch_.set_inputs(lane, clamp_);
      }
      batch_.advance(active_);
      std::vector<std::size_t> news;  // shares of which an episode ended or fell at this step
      for (int lane = 0; lane < active_;) {
        Lane& l = lanes_[lane];
        const int fell_before = l.result.fell_below_at;
        const bool done = finish_step(lane);
        if (done || l.result.fell_below_at != fell_before) news.push_back(l.share);
        if (!done) {
          ++lane;
          continue;
        }
        shares_[l.share].results[l.index] = l.result;
        ended_[l.share].push_back(l.result.training_return);
        if (start(lane, queue)) {
          ++lane;
          continue;
        }
        remove(lane);
      }
      if (!stop_early) continue;
      for (const std::size_t share : news)
        if (proves_rejection(known(share), shares_[share].bound)) abandon(share);
    }
  }

 private:
  struct Lane {
    std::unique_ptr<Environment> env;
    EnvironmentPool* pool = nullptr;  // env's
    std::size_t share = 0;
    std::size_t index = 0;  // into the share's seeds and results
    std::uint64_t seed = 0;
    bool warming_up = false;
    EpisodeResult result;
    std::vector<double> observation, action;
  };

  // The returns that bound the share's estimate from above: of its ended episodes, and of its
  // running ones that fell below its bound.
  std::vector<double> known(std::size_t share) const {
    std::vector<double> values = ended_[share];
    for (int lane = 0; lane < active_; ++lane)
      if (lanes_[lane].share == share && lanes_[lane].result.fell_below_at > 0)
        values.push_back(lanes_[lane].result.return_when_fell);
    return values;
  }

  void abandon(std::size_t share) {
    for (int lane = 0; lane < active_;) {
      Lane& l = lanes_[lane];
      if (l.share != share) {
        ++lane;
        continue;
      }
      shares_[share].results[l.index] = l.result;
      shares_[share].results[l.index].abandoned = true;
      remove(lane);
    }
  }

  // The last running lane takes the place of `lane`, whose episode is over.
  void remove(int lane) {
    --active_;
    if (lane == active_) return;
    batch_.move_lane(active_, lane);
    std::swap(lanes_[lane], lanes_[active_]);
    // The moved circuit is in both lanes now.
    circuit_of_[static_cast<std::size_t>(lane)] = circuit_of_[static_cast<std::size_t>(active_)];
  }

  // Starts the next queued episode in `lane`; false when the queue is empty.
  bool start(int lane, EpisodeQueue& queue) {
    std::size_t share = 0, i = 0;
    while (queue.pop(share, i)) {
      const BatchShare& s = shares_[share];
      if (s.task->horizon <= 0) {  // nothing to run, as in the single-episode loop
        s.results[i] = EpisodeResult{};
        continue;
      }
      Lane& l = lanes_[lane];
      if (l.env && l.pool != s.pool) l.pool->release(std::move(l.env));
      if (!l.env) {  // kept for the lane's next episode
        l.env = s.pool->acquire();
        l.pool = s.pool;
      }
      use_circuit(lane, share);
      l.share = share;
      l.index = i;
      l.warming_up = s.task->warmup_step;
      l.result = EpisodeResult{};
      l.observation.assign(static_cast<std::size_t>(l.env->observation_size()), 0.0);
      l.action.assign(static_cast<std::size_t>(l.env->action_size()), 0.0);
      l.env->reset(s.seeds[i], l.observation);
      l.seed = s.seeds[i];
      require_finite(l.observation, "observation", *l.env, l.seed, 0);
      batch_.reset(lane);
      return true;
    }
    return false;
  }

  void use_circuit(int lane, std::size_t share) {
    if (batch_.lane_circuits() != LaneCircuits::per_lane) return;
    auto& current = circuit_of_[static_cast<std::size_t>(lane)];
    if (current == share) return;
    batch_.set_circuit(lane, *shares_[share].compiled);
    current = share;
  }

  // Reads the lane's action and steps its environment; true when its episode has ended.
  bool finish_step(int lane) {
    Lane& l = lanes_[lane];
    const BatchShare& s = shares_[l.share];
    for (const int neuron : s.interface->motor_neurons())  // all that decode() reads
      potentials_[static_cast<std::size_t>(neuron)] = batch_.potential(lane, neuron);
    s.interface->decode(potentials_, l.action);
    if (l.warming_up) {  // the discarded policy step on the first observation
      l.warming_up = false;
      return false;
    }
    const EpisodeRules& rules = rules_[l.share];
    rules.check_action(l.action, *l.env, l.seed, l.result);
    const auto outcome = l.env->step(l.action, l.observation);
    rules.book(outcome, l.observation, *l.env, l.seed, l.result);
    track_fall(l.result, s.bound);
    return rules.ended(outcome, l.result);
  }

  static constexpr std::size_t kNoCircuit = static_cast<std::size_t>(-1);
  std::span<const BatchShare> shares_;
  std::vector<EpisodeRules> rules_;
  BatchSolver batch_;
  std::vector<Lane> lanes_;
  std::vector<std::size_t> circuit_of_;  // the share whose circuit each lane holds (per-lane)
  std::vector<std::vector<double>> ended_;  // per share: training returns of its ended episodes
  std::vector<double> clamp_, potentials_;
  int active_ = 0;
};

// body(i) for every i in [0, count), in parallel when count > 1. Isolated: while waiting for
// the others this thread must not pick up unrelated tasks (another agent's whole run, when
// called from the trainer's parallel loop).
template <class Body>
void in_parallel(std::size_t count, Body&& body) {
  if (count == 1) {
    body(std::size_t{0});
    return;
  }
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, count, 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
          for (std::size_t i = range.begin(); i != range.end(); ++i) body(i);
        },
        tbb::simple_partitioner());
  });
}

}  // namespace

int available_threads() {
  return std::max(1, std::min<int>(tbb::this_task_arena::max_concurrency(),
                                   static_cast<int>(tbb::global_control::active_value(
                                       tbb::global_control::max_allowed_parallelism))));
}

EpisodeResult Evaluator::episode(std::uint64_t seed, const StepObserver& observer) const {
  if (network_) {
    NetworkPolicy policy(*network_);
    return run_episode(task_, *pool_, policy, seed, observer);
  }
  RealtimePolicy policy(*compiled_, *interface_, best_isa(), task_.warmup_step);
  return run_episode(task_, *pool_, policy, seed, observer);
}

EpisodeResult Evaluator::reference_episode(std::uint64_t seed, const StepObserver& observer) const {
  if (network_) return episode(seed, observer);
  Policy policy(circuit_, *interface_, task_.solver, task_.warmup_step);
  return run_episode(task_, *pool_, policy, seed, observer);
}

std::vector<EpisodeResult> Evaluator::network_episodes(std::span<const std::uint64_t> seeds,
                                                       int max_workers,
                                                       const RejectionBound& bound) const {
  std::vector<EpisodeResult> results(seeds.size());
  const int threads =
      max_workers > 0 ? std::min(max_workers, available_threads()) : available_threads();
  const auto run = [&](std::size_t i) {
    NetworkPolicy policy(*network_);
    results[i] = run_episode(task_, *pool_, policy, seeds[i], {}, bound);
  };
  if (threads == 1) {
    for (std::size_t i = 0; i < seeds.size(); ++i) run(i);
    return results;
  }
  tbb::this_task_arena::isolate([&] {  // as episodes(): no unrelated work while waiting
    tbb::parallel_for(std::size_t{0}, seeds.size(), run);
  });
  return results;
}

std::vector<EpisodeResult> Evaluator::episodes(std::span<const std::uint64_t> seeds) const {
  return episodes(seeds, best_isa());
}

std::vector<EpisodeResult> Evaluator::episodes(std::span<const std::uint64_t> seeds, Isa isa,
                                               int max_workers) const {
  return episodes(seeds, isa, max_workers, RejectionBound{});
}

std::vector<EpisodeResult> Evaluator::episodes(std::span<const std::uint64_t> seeds, Isa isa,
                                               int max_workers, const RejectionBound& bound) const {
  // A network's episodes run one by one to their ends (with filter 1, to where they fell
  // below the bound: that alone proves the rejection); apply_rejection_bound() cuts them.
  if (network_) return network_episodes(seeds, max_workers, bound);
  std::vector<EpisodeResult> results(seeds.size());
  if (seeds.empty()) return results;
  // Enough workers for the threads, each with about an equal share of the episodes; a
  // worker's share is its number of lanes (rounded up to whole SIMD blocks).
  const std::size_t width = static_cast<std::size_t>(block_lanes(isa, task_.solver.precision));
  const std::size_t blocks = (seeds.size() + width - 1) / width;
  const int threads =
      max_workers > 0 ? std::min(max_workers, available_threads()) : available_threads();
  const std::size_t workers = std::min(blocks, static_cast<std::size_t>(threads));
  const std::size_t quota = (seeds.size() + workers - 1) / workers;
  const int lanes = static_cast<int>((quota + width - 1) / width * width);
  const BatchShare share{&task_, pool_.get(), interface_.get(), compiled_.get(), seeds, results,
                         bound};
  EpisodeQueue queue({&share, 1});
  // Several batches, or a batch that queues episodes, would stop at steps that depend on the
  // threads; they run everything and apply_rejection_bound() cuts the result instead.
  const bool one_batch = workers == 1 && quota >= seeds.size();
  in_parallel(workers, [&](std::size_t) {
    BatchWorker worker({&share, 1}, isa, lanes);
    worker.run(queue, static_cast<int>(quota), one_batch);
  });
  return results;
}

namespace {

// At most this many lanes per worker of episodes_together(): every lane holds an environment
// (a MuJoCo one about 3 MB).
constexpr std::size_t kMaxLanesTogether = 128;

}  // namespace

std::vector<std::vector<EpisodeResult>> episodes_together(std::span<const EpisodeRequest> requests,
                                                          Isa isa, int max_workers) {
  std::vector<std::vector<EpisodeResult>> results(requests.size());
  for (std::size_t r = 0; r < requests.size(); ++r) results[r].resize(requests[r].seeds.size());
  if (requests.empty()) return results;
  const int threads =
      max_workers > 0 ? std::min(max_workers, available_threads()) : available_threads();
  const Evaluator& first = *requests.front().evaluator;
  bool together = !first.network_ && first.task_.solver.precision == Precision::float32;
  for (const auto& r : requests)
    together = together && !r.evaluator->network_ &&
               r.evaluator->compiled_->structure_difference(*first.compiled_).empty();
  if (!together) {
    const auto run = [&](std::size_t r) {
      results[r] = requests[r].evaluator->episodes(requests[r].seeds, isa, 1, requests[r].bound);
    };
    if (threads == 1)
      for (std::size_t r = 0; r < requests.size(); ++r) run(r);
    else
      in_parallel(requests.size(), run);
    return results;
  }
  std::vector<BatchShare> shares;
  std::size_t total = 0;
  for (std::size_t r = 0; r < requests.size(); ++r) {
    const Evaluator& e = *requests[r].evaluator;
    shares.push_back({&e.task_, e.pool_.get(), e.interface_.get(), e.compiled_.get(),
                      requests[r].seeds, results[r], requests[r].bound});
    total += requests[r].seeds.size();
  }
  // Each worker takes whole requests, consecutive ones with about equal numbers of episodes,
  // so that a request's episodes run side by side in one batch and may stop early.
  const std::size_t workers = std::min(shares.size(), static_cast<std::size_t>(threads));
  std::vector<std::size_t> begin{0};
  std::size_t counted = 0;
  for (std::size_t r = 0; r < shares.size(); ++r) {
    counted += shares[r].seeds.size();
    if (begin.size() < workers && counted * workers >= total * begin.size() &&
        r + 1 < shares.size())
      begin.push_back(r + 1);
  }
  begin.push_back(shares.size());
  const std::size_t width = static_cast<std::size_t>(block_lanes(isa, Precision::float32));
  in_parallel(begin.size() - 1, [&](std::size_t w) {
    const std::span<const BatchShare> mine(shares.data() + begin[w], begin[w + 1] - begin[w]);
    EpisodeQueue queue(mine);
    if (queue.size() == 0) return;
    const std::size_t quota = std::min(queue.size(), kMaxLanesTogether);
    BatchWorker worker(mine, isa, static_cast<int>((quota + width - 1) / width * width));
    worker.run(queue, static_cast<int>(quota), quota == queue.size());
  });
  return results;
}

std::vector<std::uint64_t> episode_seeds(std::uint64_t seed, int count) {
  std::vector<std::uint64_t> seeds(count);
  for (int i = 0; i < count; ++i) seeds[i] = derive_seed(seed, {0x65706973ULL, std::uint64_t(i)});
  return seeds;
}

std::vector<double> training_returns(std::span<const EpisodeResult> results) {
  std::vector<double> out;
  for (const auto& r : results) out.push_back(r.training_return);
  return out;
}

std::vector<double> environment_returns(std::span<const EpisodeResult> results) {
  std::vector<double> out;
  for (const auto& r : results) out.push_back(r.environment_return);
  return out;
}

}  // namespace ncp
