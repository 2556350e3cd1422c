#pragma once
// Episodes of a circuit policy on a task's environment, and the objective estimate.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/environment.hpp"
#include "ncp/policy.hpp"
#include "ncp/task.hpp"
#include "ncp/trainable.hpp"

namespace ncp {

class CompiledCircuit;  // ncp/engine.hpp
enum class Isa;         // ncp/engine.hpp
struct EpisodeRequest;

struct EpisodeResult {
  double training_return = 0;     // with the task's shaping
  double environment_return = 0;  // the environment's own rewards
  int steps = 0;
  bool terminated = false;
  // Stopped before its end by a RejectionBound: `steps` is where it stopped, the returns are
  // not known (0).
  bool abandoned = false;
  // Under a RejectionBound on a task whose returns only fall: the first step at which the
  // running training return was below the bound (0: never), and that running return, which
  // the episode's final return cannot exceed.
  int fell_below_at = 0;
  double return_when_fell = 0;
};

// Early rejection of a candidate (method "restarts"): its episodes, run side by side one step
// at a time, may stop once the mean of the worst `filter` training returns of the episodes
// ended so far is below `below`. Its objective estimate, the mean of the worst `filter` of all
// N returns, is then below it too (exactly: the sum over sorted values is monotone), so it
// would have been rejected whatever the other episodes returned. On a task whose rewards are
// never positive (objective.nonpositive_rewards) an episode still running counts too, once its
// running return is below `below`: with the running return it had then, an upper bound of its
// final return (the rounded sum of rewards <= 0 can only fall). On a task whose returns are
// bounded above (objective.max_return) the episodes not known yet count as that bound, so
// fewer than `filter` ended ones can prove it.
struct RejectionBound {
  int filter = 0;  // 0: no bound, every episode runs to its end
  double below = 0;
  bool returns_only_fall = false;
  double max_return = std::numeric_limits<double>::infinity();
  int episodes = 0;  // N of the estimate, of which those not known count as max_return
  bool active() const { return filter > 0; }
  bool tracks_falls() const { return active() && returns_only_fall; }
};
// Makes `results` what running them side by side under `bound` gives, however they were run
// (all to their end, or some abandoned by the engine, on any number of threads or processes):
// finds the first step s at which the episodes ended by then (and, when the returns only fall,
// those that fell below the bound by then) prove the rejection, and marks
// every episode still running after s abandoned at s. Returns whether any episode was
// abandoned (a rejection proved only by the last episode's end leaves a complete estimate).
bool apply_rejection_bound(std::span<EpisodeResult> results, const RejectionBound& bound);

// What one environment step of an episode saw; spans valid during the callback only.
struct StepRecord {
  int step;                             // 1-based
  std::span<const double> observation;  // that the action was computed from
  std::span<const double> action;
  double reward;  // environment reward of this step
  double training_reward;
  std::span<const double> potentials;  // after the policy step
};
using StepObserver = std::function<void(const StepRecord&)>;

struct ReturnStats {
  double mean = 0, std = 0, min = 0, max = 0;
};
ReturnStats summarize(std::span<const double> values);
// The objective estimate: mean of the worst k of the values (k <= size).
double mean_of_worst(std::span<const double> values, int k);

// Runs episodes of one policy, a circuit or a baseline network, on one task. Construction
// validates the mapping against the policy; episodes are independent and may run on any thread.
class Evaluator {
 public:
  // `factory` replaces the task's named environment (e.g. one written in Python).
  Evaluator(const Task& task, const Trainable& policy, EnvironmentFactory factory = {});
  // Episodes on environments from `pool` (shared by many evaluators, e.g. the estimates of
  // one training agent, so that environments are made once, not once per episode).
  Evaluator(const Task& task, const Trainable& policy, std::shared_ptr<EnvironmentPool> pool);

  EpisodeResult episode(std::uint64_t seed, const StepObserver& observer = {}) const;
  // One episode per seed, spread over the available threads; results in seed order. Runs
  // the batched SIMD engine; every result equals episode(seed) exactly, whatever the number
  // of threads.
  std::vector<EpisodeResult> episodes(std::span<const std::uint64_t> seeds) const;
  // The same with a chosen kernel set (tests, benchmarks) and at most `max_workers` batches
  // run in parallel (0: as many as there are threads). Results depend on neither. Callers that
  // already keep every thread busy (the trainer's parallel agents) pass 1: splitting an
  // estimate's 20 rollouts over two batches leaves SIMD lanes empty.
  std::vector<EpisodeResult> episodes(std::span<const std::uint64_t> seeds, Isa isa,
                                      int max_workers = 0) const;
  // The same, stopping early under `bound` when one batch runs every episode from the start
  // (the trainer's case); the results are raw: pass them to apply_rejection_bound().
  std::vector<EpisodeResult> episodes(std::span<const std::uint64_t> seeds, Isa isa,
                                      int max_workers, const RejectionBound& bound) const;
  // The episode on the scalar reference solver (ncp::Solver with std::exp), for validation.
  // A network has one way of stepping: its episode().
  EpisodeResult reference_episode(std::uint64_t seed, const StepObserver& observer = {}) const;

  const Task& task() const { return task_; }
  bool runs_network() const { return network_ != nullptr; }
  // The circuit's mapping; throws ncp::Error for a network policy, which has none.
  const Interface& interface() const;
  const Circuit& circuit() const { return circuit_; }  // empty for a network policy
  VectorSizes sizes() const { return sizes_; }

 private:
  // A network's episodes, one per seed, spread over at most `max_workers` threads.
  // Under `bound` they record where their returns fell below it, and with filter 1 stop there
  // (apply_rejection_bound() makes the result what one batch would give).
  std::vector<EpisodeResult> network_episodes(std::span<const std::uint64_t> seeds, int max_workers,
                                              const RejectionBound& bound) const;

  friend std::vector<std::vector<EpisodeResult>> episodes_together(
      std::span<const EpisodeRequest> requests, Isa isa, int max_workers);
  friend class EpisodeServer;

  Task task_;  // a copy: an evaluator may outlive the Task it was made from
  std::shared_ptr<EnvironmentPool> pool_;
  VectorSizes sizes_;
  Circuit circuit_;
  std::shared_ptr<const Interface> interface_;       // null for a network
  std::shared_ptr<const CompiledCircuit> compiled_;  // the circuit for the fast engine
  std::shared_ptr<const NetworkPolicy> network_;     // copied by each episode; null for a circuit
};

// The episodes of one policy in episodes_together().
struct EpisodeRequest {
  const Evaluator* evaluator = nullptr;
  std::span<const std::uint64_t> seeds;
  RejectionBound bound{};
};
// The episodes of several policies, results[r] those of requests[r] in seed order. Raw, as
// Evaluator::episodes() gives them: after apply_rejection_bound() each request's are exactly
// what requests[r].evaluator->episodes(seeds, isa, 1, bound) gives, and before it too for a
// request of at most 128 episodes: its episodes start at once in one batch and stop early in
// the engine (a larger one's are queued and run to their ends). When every policy is a float32
// circuit of one structure (the agents of an ensemble, the candidates of a population:
// BatchSolver's LaneCircuits::per_lane) their episodes share SIMD blocks, so 20 rollouts each of
// several circuits fill the blocks that one circuit's 20 would leave partly empty; otherwise each
// runs on its own. Spread over batches of whole requests, on at most `max_workers` threads (0: as
// many as there are).
std::vector<std::vector<EpisodeResult>> episodes_together(std::span<const EpisodeRequest> requests,
                                                          Isa isa, int max_workers = 0);

// Serves the episodes of requests made from many threads at once (the agents of an ensemble,
// each on a thread of its own) with `workers` threads of its own, each stepping one batch of
// SIMD lanes: a request joins a batch with room for all its episodes at the batch's next
// step, whatever else runs there, and its caller has its results as soon as its own episodes
// are over (continuous batching). Results are raw, as Evaluator::episodes(seeds, isa, 1,
// bound) gives them: each request's episodes start at once and stop early as there. Requests
// that cannot share lanes with the first one served (another structure, float64, a network)
// or have more than 128 episodes run on the caller's thread. An error in a batch (a non-finite
// observation, a positive reward where none may be) is thrown to every caller whose episodes
// were in it.
class EpisodeServer {
 public:
  // `lanes`: the episodes a worker runs at once (at most 128; a worker with none takes any
  // request of up to 128). Fewer lanes than the callers ask for at a time keep a backlog
  // that fills every block.
  EpisodeServer(int workers, Isa isa, int lanes = 128);
  ~EpisodeServer();
  EpisodeServer(const EpisodeServer&) = delete;
  EpisodeServer& operator=(const EpisodeServer&) = delete;
  // `seconds`: set to the part of the workers' time this request's lanes took.
  std::vector<EpisodeResult> run(const EpisodeRequest& request, double* seconds = nullptr);

 private:
  struct Job;
  struct State;
  std::unique_ptr<State> state_;
};

// Threads the current TBB arena and global limit allow (at least 1): what episodes() spreads over.
int available_threads();

std::vector<std::uint64_t> episode_seeds(std::uint64_t seed, int count);
std::vector<double> training_returns(std::span<const EpisodeResult> results);
std::vector<double> environment_returns(std::span<const EpisodeResult> results);

}  // namespace ncp
