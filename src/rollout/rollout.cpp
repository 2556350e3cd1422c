#include "ncp/rollout.hpp"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "ncp/engine.hpp"
#include "ncp/error.hpp"
#include "ncp/random.hpp"

namespace ncp {
namespace {

// What an environment gives and the policy answers, checked once per step (a few values, never
// per neuron): a nan or inf observation, reward or action is an error naming the step, not a
// finite-looking return.
// The message is built out of line: the check runs for every lane and step, so it should be
// a few compares that the compiler can inline.
[[noreturn, gnu::cold, gnu::noinline]] void throw_not_finite(std::span<const double> values,
                                                             std::string_view what,
                                                             const Environment& env,
                                                             std::uint64_t seed, int step) {
  std::size_t i = 0;
  while (i + 1 < values.size() && std::isfinite(values[i])) ++i;
  throw Error(
      fmt::format("{}: step {} of the episode with seed {}: {}[{}] is {}, not a finite "
                  "number",
                  env.name(), step, seed, what, i, values[i]));
}

inline void require_finite(std::span<const double> values, std::string_view what,
                           const Environment& env, std::uint64_t seed, int step) {
  bool finite = true;
  for (const double v : values) finite = finite && std::isfinite(v);
  if (!finite) [[unlikely]]
    throw_not_finite(values, what, env, seed, step);
}

[[noreturn, gnu::cold, gnu::noinline]] void throw_reward_not_finite(double reward,
                                                                    const Environment& env,
                                                                    std::uint64_t seed, int step) {
  throw Error(
      fmt::format("{}: step {} of the episode with seed {}: the reward is {}, not a finite number",
                  env.name(), step, seed, reward));
}

inline void require_finite_reward(double reward, const Environment& env, std::uint64_t seed,
                                  int step) {
  if (!std::isfinite(reward)) [[unlikely]]
    throw_reward_not_finite(reward, env, seed, step);
}

[[noreturn, gnu::cold, gnu::noinline]] void throw_positive_reward(const Task& task, double reward,
                                                                  const Environment& env,
                                                                  std::uint64_t seed, int step) {
  throw Error(fmt::format(
      "task {}: objective.nonpositive_rewards is true, but step {} of the episode with seed {} "
      "({}) gave the training reward {}",
      task.name, step, seed, env.name(), reward));
}

[[noreturn, gnu::cold, gnu::noinline]] void throw_return_above_bound(const Task& task,
                                                                     double training_return,
                                                                     const Environment& env,
                                                                     std::uint64_t seed) {
  throw Error(fmt::format(
      "task {}: objective.max_return is {}, but the episode with seed {} ({}) ended with the "
      "training return {} (a longer horizon or a larger shaping needs a larger bound; "
      "--set objective.max_return=none drops it)",
      task.name, task.objective.max_return, seed, env.name(), training_return));
}

double shaping_bonus(const ShapingSpec& shaping, double reward, std::span<const double> action,
                     std::span<const double> obs) {
  switch (shaping.kind) {
    case ShapingSpec::Kind::none:
      return 0;
    case ShapingSpec::Kind::centering_bonus:
      return reward > 0 ? shaping.scale * (1.0 - std::abs(obs[shaping.observation])) : 0;
    case ShapingSpec::Kind::work_bonus:
      return shaping.scale * action[shaping.action] * obs[shaping.observation];
  }
  return 0;
}

// The shaping's indices exist in the environment's vectors.
void check_shaping(const Task& task, VectorSizes sizes) {
  const ShapingSpec& s = task.shaping;
  if (s.kind == ShapingSpec::Kind::none) return;
  if (s.observation >= sizes.observation)
    throw Error(fmt::format(
        "task {}: shaping.observation is {}, but there are only {} observation{}", task.name,
        s.observation, sizes.observation, sizes.observation == 1 ? "" : "s"));
  if (s.kind == ShapingSpec::Kind::work_bonus && s.action >= sizes.action)
    throw Error(fmt::format("task {}: shaping.action is {}, but there are only {} action{}",
                            task.name, s.action, sizes.action, sizes.action == 1 ? "" : "s"));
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
  // Books the step that `action` gave `outcome` and `observation`; returns the shaped reward.
  double book(std::span<const double> action, const StepResult& outcome,
              std::span<const double> observation, const Environment& env, std::uint64_t seed,
              EpisodeResult& result) const {
    const int step = result.steps + 1;
    require_finite(observation, "observation", env, seed, step);
    require_finite_reward(outcome.reward, env, seed, step);
    const double training_reward =
        outcome.reward + shaping_bonus(task_.shaping, outcome.reward, action, observation);
    if (task_.objective.nonpositive_rewards && training_reward > 0) [[unlikely]]
      throw_positive_reward(task_, training_reward, env, seed, step);
    result.steps = step;
    result.environment_return += outcome.reward;
    result.training_return += training_reward;
    if (outcome.terminated || outcome.truncated) result.terminated = outcome.terminated;
    return training_reward;
  }
  // Whether the episode has ended; an ended one's training return is checked against
  // objective.max_return.
  bool ended(const StepResult& outcome, const EpisodeResult& result, const Environment& env,
             std::uint64_t seed) const {
    if (!(outcome.terminated || outcome.truncated || result.steps >= task_.horizon)) return false;
    if (result.training_return > task_.objective.max_return) [[unlikely]]
      throw_return_above_bound(task_, result.training_return, env, seed);
    return true;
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

// `known`: the upper bounds of the final returns known so far. Every other episode of the
// estimate counts as max_return (infinite where the task declares none, so that then `filter`
// known ones are needed): a mean of the worst k summed in order cannot fall when a value rises
// (rounding is monotone), so the estimate is at most the mean of these bounds.
bool proves_rejection(std::vector<double> known, const RejectionBound& bound) {
  if (!bound.active()) return false;
  known.resize(std::max(static_cast<std::size_t>(std::max(bound.episodes, 0)), known.size()),
               bound.max_return);
  return known.size() >= static_cast<std::size_t>(bound.filter) &&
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
  check_shaping(task, sizes_);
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
    const double training_reward = rules.book(action, outcome, observation, *env, seed, result);
    track_fall(result, bound);
    if (observer)
      observer(
          {result.steps, previous, action, outcome.reward, training_reward, policy.potentials()});
    if (rules.ended(outcome, result, *env, seed)) return result;
    // With filter 1 an episode that fell below the bound proves the rejection on its own.
    if (bound.filter == 1 && result.fell_below_at > 0) {
      result.abandoned = true;
      return result;
    }
  }
}

// One policy's episodes in a batch: what runs them, their seeds, results and bound, and how
// they are doing.
struct BatchShare {
  const Task* task;
  std::shared_ptr<EnvironmentPool> pool;  // shared: a served batch's lanes keep environments
  const Interface* interface;
  const CompiledCircuit* compiled;
  std::span<const std::uint64_t> seeds;
  std::span<EpisodeResult> results;
  RejectionBound bound;
  bool stop_early = false;      // all its episodes started at once: stop once rejected
  int running = 0;              // episodes in lanes now
  std::vector<double> ended{};  // training returns of its ended episodes
  double seconds = 0;           // its lanes' part of the batch's time (served requests)
};

// The episodes workers take, in order: (share, episode) pairs behind one atomic counter,
// which workers of one share's episodes have in common (each with its own copies of the shares,
// whose running counts are its own).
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

// A batch of SIMD lanes, each running one episode of a share (policies of one structure: with
// LaneCircuits::per_lane each lane holds its policy's circuit). Episodes come from a queue
// (run()), possibly shared with other workers, or a whole share at a time (admit(), step()).
// A lane whose episode ends takes the next queued one, or the last running lane moves into it
// so that the running lanes stay packed and finished ones cost nothing. Every episode's result
// depends only on its policy and seed, so neither the split between workers nor the lane it
// ran in matters; a share whose episodes all started at once stops them as soon as the ended
// ones (or those fallen below its bound) prove its rejection, as one batch of its own would.
class BatchWorker {
 public:
  BatchWorker(const BatchShare& model, Isa isa, int lanes, LaneCircuits lane_circuits)
      : batch_(*model.compiled, lanes, isa, lane_circuits),
        lanes_(static_cast<std::size_t>(lanes)),
        circuit_of_(static_cast<std::size_t>(lanes), nullptr),
        clamp_(model.interface->clamped_neurons().size()),
        potentials_(static_cast<std::size_t>(model.compiled->size())) {}
  ~BatchWorker() {
    for (auto& lane : lanes_)
      if (lane.env) lane.pool->release(std::move(lane.env));
  }
  BatchWorker(const BatchWorker&) = delete;
  BatchWorker& operator=(const BatchWorker&) = delete;

  int lanes() const { return static_cast<int>(lanes_.size()); }
  int active() const { return active_; }

  // Runs episodes from `queue` of `shares` (this worker's copies), at most `quota` at a time,
  // to the last.
  void run(EpisodeQueue& queue, std::span<BatchShare> shares, int quota) {
    const Queued queued{&queue, shares};
    while (active_ < quota && start_queued(active_, queued)) ++active_;
    while (active_ > 0) step(&queued, nullptr);
  }

  // Starts every episode of `share` now (it needs lanes() - active() lanes).
  void admit(BatchShare& share) {
    share.stop_early = true;
    // Circuits of shares served earlier are gone, and a new one may have the address of one.
    std::fill(circuit_of_.begin() + active_, circuit_of_.end(), nullptr);
    for (std::size_t i = 0; i < share.seeds.size(); ++i) {
      if (share.task->horizon <= 0) {  // nothing to run, as in the single-episode loop
        share.results[i] = EpisodeResult{};
        continue;
      }
      start(active_++, share, i);
    }
  }

  struct Queued {
    EpisodeQueue* queue;
    std::span<BatchShare> shares;
  };

  // One environment step of every running episode. A lane whose episode ends takes the next
  // one of `queued`, if any; shares with no episode left running go to `done`.
  void step(const Queued* queued, std::vector<BatchShare*>* done) {
    for (int lane = 0; lane < active_; ++lane) {
      lanes_[lane].share->interface->encode(lanes_[lane].observation, clamp_);
      batch_.set_inputs(lane, clamp_);
    }
    batch_.advance(active_);
    // Every lane's action first: the decodings of different lanes (divisions) then overlap.
    for (int lane = 0; lane < active_; ++lane) decode_action(lane);
    std::vector<BatchShare*>& news = news_;  // of which an episode ended or fell at this step
    news.clear();
    for (int lane = 0; lane < active_;) {
      Lane& l = lanes_[lane];
      BatchShare& share = *l.share;
      const int fell_before = l.result.fell_below_at;
      const bool ended = finish_step(lane);
      if (ended || l.result.fell_below_at != fell_before) news.push_back(&share);
      if (!ended) {
        ++lane;
        continue;
      }
      share.results[l.index] = l.result;
      share.ended.push_back(l.result.training_return);
      --share.running;
      if (done && share.running == 0) done->push_back(&share);
      if (queued && start_queued(lane, *queued)) {
        ++lane;
        continue;
      }
      remove(lane);
    }
    std::sort(news.begin(), news.end());
    news.erase(std::unique(news.begin(), news.end()), news.end());
    for (BatchShare* share : news)
      if (share->stop_early && share->running > 0 &&
          proves_rejection(known(*share), share->bound)) {
        abandon(*share);
        if (done) done->push_back(share);
      }
  }

 private:
  struct Lane {
    std::unique_ptr<Environment> env;
    std::shared_ptr<EnvironmentPool> pool;  // env's
    BatchShare* share = nullptr;
    std::size_t index = 0;  // into the share's seeds and results
    std::uint64_t seed = 0;
    bool warming_up = false;
    EpisodeResult result;
    std::vector<double> observation, action;
  };

  // The returns that bound the share's estimate from above: of its ended episodes, and of its
  // running ones that fell below its bound.
  std::vector<double> known(const BatchShare& share) const {
    std::vector<double> values = share.ended;
    for (int lane = 0; lane < active_; ++lane)
      if (lanes_[lane].share == &share && lanes_[lane].result.fell_below_at > 0)
        values.push_back(lanes_[lane].result.return_when_fell);
    return values;
  }

  void abandon(BatchShare& share) {
    for (int lane = 0; lane < active_;) {
      Lane& l = lanes_[lane];
      if (l.share != &share) {
        ++lane;
        continue;
      }
      share.results[l.index] = l.result;
      share.results[l.index].abandoned = true;
      --share.running;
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
  bool start_queued(int lane, const Queued& queued) {
    std::size_t s = 0, i = 0;
    while (queued.queue->pop(s, i)) {
      BatchShare& share = queued.shares[s];
      if (share.task->horizon <= 0) {  // nothing to run, as in the single-episode loop
        share.results[i] = EpisodeResult{};
        continue;
      }
      start(lane, share, i);
      return true;
    }
    return false;
  }

  void start(int lane, BatchShare& share, std::size_t i) {
    Lane& l = lanes_[lane];
    if (l.env && l.pool != share.pool) l.pool->release(std::move(l.env));
    if (!l.env) {  // kept for the lane's next episode
      l.env = share.pool->acquire();
      l.pool = share.pool;
    }
    if (batch_.lane_circuits() == LaneCircuits::per_lane &&
        circuit_of_[static_cast<std::size_t>(lane)] != share.compiled) {
      batch_.set_circuit(lane, *share.compiled);
      circuit_of_[static_cast<std::size_t>(lane)] = share.compiled;
    }
    l.share = &share;
    l.index = i;
    l.warming_up = share.task->warmup_step;
    l.result = EpisodeResult{};
    l.observation.assign(static_cast<std::size_t>(l.env->observation_size()), 0.0);
    l.action.assign(static_cast<std::size_t>(l.env->action_size()), 0.0);
    l.env->reset(share.seeds[i], l.observation);
    l.seed = share.seeds[i];
    require_finite(l.observation, "observation", *l.env, l.seed, 0);
    batch_.reset(lane);
    ++share.running;
  }

  void decode_action(int lane) {
    Lane& l = lanes_[lane];
    const Interface& interface = *l.share->interface;
    for (const int neuron : interface.motor_neurons())  // all that decode() reads
      potentials_[static_cast<std::size_t>(neuron)] = batch_.potential(lane, neuron);
    interface.decode(potentials_, l.action);
  }

  // Steps the lane's environment with its decoded action; true when its episode has ended.
  bool finish_step(int lane) {
    Lane& l = lanes_[lane];
    const BatchShare& s = *l.share;
    if (l.warming_up) {  // the discarded policy step on the first observation
      l.warming_up = false;
      return false;
    }
    const EpisodeRules rules(*s.task);
    rules.check_action(l.action, *l.env, l.seed, l.result);
    const auto outcome = l.env->step(l.action, l.observation);
    rules.book(l.action, outcome, l.observation, *l.env, l.seed, l.result);
    track_fall(l.result, s.bound);
    return rules.ended(outcome, l.result, *l.env, l.seed);
  }

  BatchSolver batch_;
  std::vector<Lane> lanes_;
  std::vector<const CompiledCircuit*> circuit_of_;  // whose numbers each lane holds (per-lane)
  std::vector<double> clamp_, potentials_;
  std::vector<BatchShare*> news_;  // step()'s, kept to spare an allocation per step
  int active_ = 0;
};

// body(i) for every i in [0, count), in parallel unless `threads` is 1 (0: no limit). Isolated:
// while waiting for the others this thread must not pick up unrelated tasks (another agent's whole
// run, when called from the trainer's parallel loop).
template <class Body>
void in_parallel(std::size_t count, Body&& body, int threads = 0) {
  if (count == 1 || threads == 1) {
    for (std::size_t i = 0; i < count; ++i) body(i);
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
  BatchShare share{&task_, pool_, interface_.get(), compiled_.get(), seeds, results, bound};
  EpisodeQueue queue({&share, 1});
  // Several batches, or a batch that queues episodes, would stop at steps that depend on the
  // threads; they run everything and apply_rejection_bound() cuts the result instead.
  share.stop_early = workers == 1 && quota >= seeds.size();
  in_parallel(workers, [&](std::size_t) {
    BatchShare mine = share;
    BatchWorker worker(mine, isa, lanes, LaneCircuits::shared);
    worker.run(queue, {&mine, 1}, static_cast<int>(quota));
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
    in_parallel(requests.size(), run, threads);
    return results;
  }
  std::vector<BatchShare> shares;
  std::size_t total = 0;
  for (std::size_t r = 0; r < requests.size(); ++r) {
    const Evaluator& e = *requests[r].evaluator;
    shares.push_back({&e.task_, e.pool_, e.interface_.get(), e.compiled_.get(), requests[r].seeds,
                      results[r], requests[r].bound});
    total += requests[r].seeds.size();
  }
  // Batches of whole requests, consecutive ones, so that a request's episodes run side by side
  // and may stop early: about an equal share of the episodes for each thread, at most
  // kMaxLanesTogether lanes (a request with more episodes is a batch of its own, queued).
  const std::size_t target = std::clamp<std::size_t>(
      (total + static_cast<std::size_t>(threads) - 1) / static_cast<std::size_t>(threads), 1,
      kMaxLanesTogether);
  std::vector<std::size_t> begin{0};
  std::size_t in_batch = 0;
  for (std::size_t r = 0; r < shares.size(); ++r) {
    const std::size_t episodes = shares[r].seeds.size();
    if (in_batch > 0 && in_batch + episodes > target) {
      begin.push_back(r);
      in_batch = 0;
    }
    in_batch += episodes;
  }
  begin.push_back(shares.size());
  const std::size_t width = static_cast<std::size_t>(block_lanes(isa, Precision::float32));
  in_parallel(
      begin.size() - 1,
      [&](std::size_t b) {
        const std::span<BatchShare> mine(shares.data() + begin[b], begin[b + 1] - begin[b]);
        EpisodeQueue queue(mine);
        if (queue.size() == 0) return;
        const std::size_t quota = std::min(queue.size(), kMaxLanesTogether);
        for (auto& share : mine) share.stop_early = quota == queue.size();
        BatchWorker worker(mine.front(), isa, static_cast<int>((quota + width - 1) / width * width),
                           LaneCircuits::per_lane);
        worker.run(queue, mine, static_cast<int>(quota));
      },
      threads);
  return results;
}

// ---------------------------------------------------------------------------------------
// Served episodes

namespace {
// Lanes of one server worker's batch: eight 16-lane blocks, the 20 rollouts of six agents.
constexpr int kServerLanes = 128;
}  // namespace

struct EpisodeServer::Job {
  explicit Job(BatchShare s) : share(std::move(s)) {}
  BatchShare share;
  bool done = false;
  std::exception_ptr failure;
  std::condition_variable finished;
};

struct EpisodeServer::State {
  Isa isa;
  int lanes = kServerLanes;  // a worker's episodes at once, unless it has none
  std::mutex mutex;
  std::condition_variable work;
  std::deque<Job*> queue;
  std::atomic<std::size_t> queued{0};  // jobs in the queue: read without the mutex
  std::size_t queued_lanes = 0;        // their episodes
  std::vector<std::size_t> reserved;   // per worker: the episodes of the jobs it runs
  bool stopping = false;
  std::optional<CompiledCircuit> model;  // the first request's: the structure served
  std::vector<std::thread> threads;

  void serve(std::size_t worker);
  // Moves queued jobs into the worker's batch while they fit and its share of the episodes
  // allows (the caller holds the mutex).
  void admit(std::size_t worker, std::unique_ptr<BatchWorker>& batch, std::vector<Job*>& admitted);
  // Marks `job` done (the caller holds the mutex).
  static void finish(Job& job, std::exception_ptr failure = {}) {
    job.failure = std::move(failure);
    job.done = true;
    job.finished.notify_one();
  }
  // Ends the worker's jobs with `failure` and drops its batch (the caller holds the mutex).
  void fail(std::size_t worker, std::unique_ptr<BatchWorker>& batch, std::vector<Job*>& admitted,
            const std::exception_ptr& failure) {
    for (Job* j : admitted) finish(*j, failure);
    admitted.clear();
    reserved[worker] = 0;
    batch.reset();
  }
};

void EpisodeServer::State::admit(std::size_t worker, std::unique_ptr<BatchWorker>& batch,
                                 std::vector<Job*>& admitted) {
  // In order, so that a large request is not passed over for ever; a worker takes no more than
  // its part of all episodes, so that every worker has some (a worker without any takes one).
  while (!queue.empty()) {
    Job& job = *queue.front();
    const std::size_t episodes = job.share.seeds.size();
    std::size_t all = queued_lanes;
    for (const std::size_t r : reserved) all += r;
    const std::size_t fair = (all + reserved.size() - 1) / reserved.size();
    if (reserved[worker] > 0 && reserved[worker] + episodes > fair) return;
    if (!batch)
      batch = std::make_unique<BatchWorker>(job.share, isa, kServerLanes, LaneCircuits::per_lane);
    // Within `lanes` (a worker without episodes takes any that fit its batch): a backlog of
    // waiting requests keeps the blocks full, where room for all would leave lanes idle while
    // each agent prepares its next request.
    const int room = (batch->active() == 0 ? kServerLanes : lanes) - batch->active();
    if (room < static_cast<int>(episodes)) return;
    queue.pop_front();
    --queued;
    queued_lanes -= episodes;
    try {
      batch->admit(job.share);
    } catch (...) {  // an environment failed to reset: the batch's jobs fail with the error
      const auto failure = std::current_exception();
      finish(job, failure);
      fail(worker, batch, admitted, failure);
      return;
    }
    if (job.share.running == 0) {
      finish(job);
      continue;
    }
    admitted.push_back(&job);
    reserved[worker] += episodes;
  }
}

void EpisodeServer::State::serve(std::size_t worker) {
  std::unique_ptr<BatchWorker> batch;
  std::vector<Job*> admitted;
  std::vector<BatchShare*> done;
  std::vector<int> share_lanes;
  for (;;) {
    if (queued.load() > 0 || !batch || batch->active() == 0) {
      std::unique_lock lock(mutex);
      admit(worker, batch, admitted);
      if (!batch || batch->active() == 0) {
        if (stopping && queue.empty()) return;
        work.wait(lock);
        continue;
      }
    }
    share_lanes.clear();  // each admitted job's in this step
    for (const Job* j : admitted) share_lanes.push_back(j->share.running);
    const int active = batch->active();
    const auto start = std::chrono::steady_clock::now();
    std::exception_ptr failure;
    done.clear();
    try {
      batch->step(nullptr, &done);
    } catch (...) {
      failure = std::current_exception();
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (std::size_t i = 0; i < admitted.size(); ++i)  // the step's time, by lanes
      admitted[i]->share.seconds += seconds * share_lanes[i] / active;
    if (!failure && done.empty()) continue;
    const std::lock_guard lock(mutex);
    if (failure) {  // the batch's state is unknown: every job in it fails with the error
      fail(worker, batch, admitted, failure);
      continue;
    }
    for (BatchShare* share : done) {
      const auto it = std::find_if(admitted.begin(), admitted.end(),
                                   [&](const Job* j) { return &j->share == share; });
      if (it == admitted.end()) continue;
      reserved[worker] -= share->seeds.size();
      finish(**it);
      admitted.erase(it);
    }
    if (queued.load() > 0) work.notify_all();  // the others' part of the queue may have grown
  }
}

EpisodeServer::EpisodeServer(int workers, Isa isa, int lanes) : state_(std::make_unique<State>()) {
  state_->isa = isa;
  state_->lanes = std::clamp(lanes, 1, kServerLanes);
  state_->reserved.assign(static_cast<std::size_t>(std::max(1, workers)), 0);
  for (std::size_t w = 0; w < state_->reserved.size(); ++w)
    state_->threads.emplace_back([state = state_.get(), w] { state->serve(w); });
}

EpisodeServer::~EpisodeServer() {
  {
    const std::lock_guard lock(state_->mutex);
    state_->stopping = true;
  }
  state_->work.notify_all();
  for (auto& t : state_->threads) t.join();
}

std::vector<EpisodeResult> EpisodeServer::run(const EpisodeRequest& request, double* seconds) {
  const Evaluator& e = *request.evaluator;
  std::vector<EpisodeResult> results(request.seeds.size());
  Job job(BatchShare{&e.task_, e.pool_, e.interface_.get(), e.compiled_.get(), request.seeds,
                     results, request.bound});
  std::unique_lock lock(state_->mutex);
  if (!state_->model && !e.network_ && e.task_.solver.precision == Precision::float32)
    state_->model = *e.compiled_;
  const bool served = !e.network_ && state_->model &&
                      request.seeds.size() <= static_cast<std::size_t>(kServerLanes) &&
                      e.compiled_->structure_difference(*state_->model).empty();
  if (!served) {
    lock.unlock();
    const auto start = std::chrono::steady_clock::now();
    results = e.episodes(request.seeds, state_->isa, 1, request.bound);
    if (seconds)
      *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return results;
  }
  state_->queue.push_back(&job);
  ++state_->queued;
  state_->queued_lanes += request.seeds.size();
  state_->work.notify_all();  // an idle worker takes it, whichever has room
  job.finished.wait(lock, [&] { return job.done; });
  if (job.failure) std::rethrow_exception(job.failure);
  if (seconds) *seconds = job.share.seconds;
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
