#pragma once
// Search-based training (search.md, paper Algorithm 1): random search with the original
// perturbation scheme and the objective indicator, for an ensemble of independent agents.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/environment.hpp"
#include "ncp/random.hpp"
#include "ncp/rollout.hpp"
#include "ncp/task.hpp"

namespace ncp {

// Runs the episodes of one objective estimate or evaluation of agent `agent`, results in
// seed order. The default runs them here (spread over this process's threads); a distributed
// runner runs its share and exchanges the results.
using RolloutRunner = std::function<std::vector<EpisodeResult>(
    const Evaluator& evaluator, std::span<const std::uint64_t> seeds, int agent)>;

// Runs body(a) for every agent a in [0, agents), in parallel, and returns when all are done
// (rethrowing an exception of one). The default is a parallel_for over this process's threads,
// which may run several agents one after the other on one thread; a distributed run needs
// every agent under way at once (an agent waits for the other processes' share of its
// rollouts, which they compute only when they run that agent too).
using AgentScheduler = std::function<void(int agents, const std::function<void(int)>& body)>;

// The text of agent `agent`'s checkpoint `file` when resuming; nullopt when it has none (it
// starts afresh). The default reads the file; a distributed run reads it on the process that
// writes the outputs and sends it to the others, which may not share its filesystem.
using CheckpointSource =
    std::function<std::optional<std::string>(int agent, const std::filesystem::path& file)>;

struct TrainOptions {
  int agents = 0;       // 0: the task's
  int iterations = -1;  // -1: the task's
  std::uint64_t seed = 1;
  std::filesystem::path out_dir;            // empty: keep nothing on disk
  bool resume = false;                      // continue the run in out_dir
  EnvironmentFactory environment;           // empty: the task's named environment
  const std::atomic<bool>* stop = nullptr;  // set to stop soon with a checkpoint
  RolloutRunner runner;                     // empty: run every rollout in this process
  bool write_outputs = true;                // false on all but one process of a distributed run
  AgentScheduler schedule_agents;           // empty: a parallel_for over the agents
  CheckpointSource checkpoint_source;       // empty: read out_dir/agent-NN/checkpoint.json
};

// One row of an agent's learning curve.
struct CurvePoint {
  int iteration = 0;
  double objective = 0;  // f(theta) of the current parameters
  double evaluation = std::numeric_limits<double>::quiet_NaN();  // mean over eval_episodes
  double running_mean = 0;  // mean of every objective estimate so far
  double elapsed_seconds = 0;
  std::int64_t environment_steps = 0;
};

// Everything an agent needs to continue exactly where it stopped.
struct AgentState {
  int agent = 0;
  int iteration = 0;  // iterations completed
  std::vector<double> theta;
  double objective = 0;
  std::array<int, kParameterKinds> counts{};  // n_kind
  int stall = 0;
  std::uint64_t estimates = 0;  // objective estimates made (names their episode seeds)
  double estimate_sum = 0;
  RandomState random{};
  std::int64_t environment_steps = 0;
  double elapsed_seconds = 0;
  std::vector<CurvePoint> curve;
  bool finished = false;
};

struct AgentResult {
  int agent = 0;
  Circuit circuit;
  double final_mean = 0, final_std = 0;  // over the task's success.episodes fresh episodes
  std::uint64_t final_seed = 0;          // `ncp run --seed` repeating that evaluation
  double average_over_training = 0;      // running mean of all objective estimates
  bool success = false;
  int iterations = 0;
  std::int64_t environment_steps = 0;
};

struct MeanStd {
  double mean = 0, std = 0;
};

struct TrainResult {
  std::vector<AgentResult> agents;
  double success_rate = 0;
  MeanStd final_return;  // over the successful agents (paper Table 2)
  MeanStd average_over_training;
  int best_agent = 0;
  bool interrupted = false;  // stopped by TrainOptions::stop before the end
};

struct Progress {
  int agent;
  int iteration;
  int iterations;
  double objective;
  double last_evaluation;  // NaN before the first
};
using ProgressCallback = std::function<void(const Progress&)>;

// Runs (or resumes) the ensemble. Bit-identical results for the same seed and settings,
// whatever the number of threads and however often the run was interrupted and resumed.
// Throws ncp::Error for bad settings before any work starts.
TrainResult train(const Task& task, const Circuit& initial, const TrainOptions& options,
                  const ProgressCallback& progress = {});

// One agent's search, step by step (the building block of train()).
class RandomSearchAgent {
 public:
  RandomSearchAgent(const Task& task, const Circuit& initial, EnvironmentFactory environment,
                    std::uint64_t seed, int agent, RolloutRunner runner = {});
  RandomSearchAgent(const Task& task, const Circuit& initial, EnvironmentFactory environment,
                    std::uint64_t seed, AgentState state, RolloutRunner runner = {});

  void iterate();  // one iteration of Algorithm 1
  const AgentState& state() const { return state_; }
  Circuit circuit() const;  // with the current theta
  double evaluate(int episodes, std::uint64_t salt, double* std_out = nullptr) const;
  // The seed whose episode_seeds() evaluate(.., salt) uses now: `ncp run --seed` with it
  // repeats that evaluation exactly.
  std::uint64_t evaluation_seed(std::uint64_t salt) const;

 private:
  double estimate(std::span<const double> theta);
  std::vector<EpisodeResult> run(const Evaluator& evaluator,
                                 std::span<const std::uint64_t> seeds) const;
  void perturb(std::vector<double>& theta, int kind, int count, double std);
  void clip(std::vector<double>& theta) const;
  void record_curve_point(double evaluation);

  Task task_;  // a copy: an agent may outlive the Task it was made from
  Circuit base_;
  EnvironmentFactory environment_;
  std::shared_ptr<EnvironmentPool> pool_;  // environments reused by all estimates
  RolloutRunner runner_;
  std::uint64_t seed_;
  std::vector<ParameterInfo> layout_;
  std::array<std::vector<int>, kParameterKinds> indices_;  // parameter indices by kind
  Random random_;
  AgentState state_;
};

}  // namespace ncp
