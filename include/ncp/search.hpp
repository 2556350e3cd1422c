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
#include "ncp/trainable.hpp"

namespace ncp {

// Runs the episodes of one objective estimate or evaluation of agent `agent`, results in
// seed order. The default runs them here (spread over this process's threads); a distributed
// runner runs its share and exchanges the results. Episodes may stop early under `bound`
// (Evaluator::episodes); the agent passes what it gets to apply_rejection_bound().
using RolloutRunner = std::function<std::vector<EpisodeResult>(
    const Evaluator& evaluator, std::span<const std::uint64_t> seeds, int agent,
    const RejectionBound& bound)>;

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

enum class LaneSharing { automatic, always, never };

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
  // Whether the agents' rollouts share SIMD blocks (an EpisodeServer; float32 circuits, more
  // agents than threads, no runner or scheduler of the caller's): automatic does when an
  // objective estimate's rollouts fill at most half a block (parking's one), where it pays
  // (docs/performance.md). The results are the same either way.
  LaneSharing lane_sharing = LaneSharing::automatic;
};

// A training run as its directory records it (run.json): what `ncp train --out DIR --resume`
// continues without the run's command. `overrides` are the `--set` assignments that turn the
// task file's task into the run's (so `task` is the run's, setting by setting).
struct RecordedRun {
  std::string task_source;  // the built-in task's name, or the task file's path
  std::vector<std::string> overrides;
  Task task;
  Trainable initial;
  std::uint64_t seed = 1;
  int agents = 0;
  int iterations = 0;
};

// Throws ncp::Error naming the file when `dir` holds no readable run, its task cannot be
// found, or a recorded setting cannot be restored by an override.
RecordedRun read_recorded_run(const std::filesystem::path& dir);

// One row of an agent's learning curve.
struct CurvePoint {
  int iteration = 0;
  double objective = 0;  // f(theta) of the current parameters
  double evaluation = std::numeric_limits<double>::quiet_NaN();  // mean over eval_episodes
  double running_mean = 0;  // mean of every complete objective estimate (worst-k mean) so far
  double elapsed_seconds = 0;
  std::int64_t environment_steps = 0;
  // Mean, over every complete objective estimate so far, of the plain mean of its N returns:
  // the original's "average return over training" (paper Table 2).
  double running_mean_return = 0;
  int restarts = 0;  // restarts of the search so far (method "restarts")
};

// Everything an agent needs to continue exactly where it stopped.
struct AgentState {
  int agent = 0;
  int iteration = 0;  // iterations completed
  std::vector<double> theta;
  double objective = 0;
  std::array<int, kScheduledKinds> counts{};  // n_kind (a circuit's)
  double noise = 0;                           // a network's perturbation std (0 for a circuit)
  int stall = 0;
  double step_scale = 1;        // search.step_success_rate: the success rule's factor on every std
  std::uint64_t estimates = 0;  // objective estimates made (names their episode seeds)
  // Estimates of candidates stopped early by search.early_rejection: their values are not
  // known, so the running means below are over the other estimates.
  std::uint64_t rejected_early = 0;
  // search.common_seeds: the episode seed set in use (names its seeds) and its iterations.
  std::uint64_t seed_set = 0;
  int seed_set_age = 0;
  double estimate_sum = 0;  // of the worst-k means
  double return_sum = 0;    // of the plain means of the N returns
  RandomState random{};
  std::int64_t environment_steps = 0;
  double elapsed_seconds = 0;
  std::vector<CurvePoint> curve;
  // search.stop_when_solved: the agent stopped before its budget was spent, solved.
  bool stopped_solved = false;
  // Method "restarts": the best evaluated parameters over every run (the agent's result), the
  // best evaluation of the current run, the start of its progress window with the run's best
  // evaluation then (-inf: at the run's first evaluation), and the restarts so far.
  // elite_evaluation is the elite's score: its evaluation, or the mean of its check on
  // search.confirm_episodes more episodes when the evaluation reached the threshold.
  std::vector<double> elite_theta;
  double elite_evaluation = -std::numeric_limits<double>::infinity();
  int confirmations = 0;  // checks of evaluations at the threshold (docs/training.md)
  double run_best_evaluation = -std::numeric_limits<double>::infinity();
  int window_iteration = 0;
  double window_evaluation = -std::numeric_limits<double>::infinity();
  int restarts = 0;
  // The first evaluation that reached the success threshold (-1: none yet).
  int first_success_iteration = -1;
  std::int64_t first_success_steps = -1;
  // The first evaluation at which a restart was due but withheld because the budget was about
  // to end (-1: none): there a run given more iterations from the start would have restarted,
  // so a run extended past it (ncp train --resume --iterations) differs from such a run.
  int restart_withheld_iteration = -1;
};

struct AgentResult {
  int agent = 0;
  Trainable policy;                            // the trained circuit, or network
  double final_mean = 0, final_std = 0;        // over the task's success.episodes fresh episodes
  std::uint64_t final_seed = 0;                // `ncp run --seed` repeating that evaluation
  double average_over_training = 0;            // paper Table 2: running mean of the plain means
  double average_objective_over_training = 0;  // running mean of the worst-k objective
  bool success = false;
  int iterations = 0;
  int restarts = 0;
  int confirmations = 0;  // checks of evaluations at the threshold (docs/training.md)
  std::int64_t environment_steps = 0;
  // The agent's search, over every session of the run (not in summary.json, which is the same
  // for the same seed whatever the machine).
  double training_seconds = 0;
  std::uint64_t estimates = 0, rejected_early = 0;  // objective estimates, those stopped early
  int first_success_iteration = -1;                 // first evaluation at the threshold; -1: never
  std::int64_t first_success_steps = -1;
  int restart_withheld_iteration = -1;  // AgentState's
  bool stopped_solved = false;          // search.stop_when_solved stopped it before its budget
  // What the known local optimum it ended in is (the task's [[success.trap]]), if any.
  std::optional<std::string> trap;
};

struct MeanStd {
  double mean = 0, std = 0;
};

struct TrainResult {
  std::vector<AgentResult> agents;
  double success_rate = 0;
  // Over the successful agents (paper Table 2); nullopt when none succeeded.
  std::optional<MeanStd> final_return;
  std::optional<MeanStd> average_over_training;
  std::optional<MeanStd> average_objective_over_training;
  int best_agent = 0;
  bool interrupted = false;  // stopped by TrainOptions::stop before the end
  // The iterations of the run this one extended (a resume with more iterations), or -1.
  int extended_from = -1;
  // The share of all agents' objective estimates that ran to the end (1 without early
  // rejection): what the averages over training are over.
  double complete_estimates() const;
};

struct Progress {
  int agent;
  int iteration;
  int iterations;
  double objective;
  double last_evaluation;  // NaN before the first
  int restarts = 0;
  bool stopped_solved = false;  // search.stop_when_solved: done before `iterations`
  // A resumed agent's state from its checkpoint, reported before a thread reaches it.
  bool queued = false;
};
using ProgressCallback = std::function<void(const Progress&)>;

// Runs (or resumes) the ensemble. Bit-identical results for the same seed and settings,
// whatever the number of threads and however often the run was interrupted and resumed.
// Throws ncp::Error for bad settings before any work starts.
// `initial` is the circuit to train, or a network (make_network) to train instead.
TrainResult train(const Task& task, const Trainable& initial, const TrainOptions& options,
                  const ProgressCallback& progress = {});

// One agent's search, step by step (the building block of train()).
class RandomSearchAgent {
 public:
  // `environments`: a pool the agent's episodes take environments from (of `environment`'s
  // kind; several agents may share one); empty: a pool of its own.
  RandomSearchAgent(const Task& task, const Trainable& initial, EnvironmentFactory environment,
                    std::uint64_t seed, int agent, RolloutRunner runner = {},
                    std::shared_ptr<EnvironmentPool> environments = {});
  RandomSearchAgent(const Task& task, const Trainable& initial, EnvironmentFactory environment,
                    std::uint64_t seed, AgentState state, RolloutRunner runner = {},
                    std::shared_ptr<EnvironmentPool> environments = {});

  void iterate();  // one iteration of the task's search method
  // The clock of the agent's elapsed_seconds: seconds spent on this agent so far (default:
  // the steady clock; agents whose rollouts share batches are charged their lanes' part).
  void use_clock(std::function<double()> seconds) { clock_ = std::move(seconds); }
  const AgentState& state() const { return state_; }
  Trainable policy() const;                               // with the current theta
  Circuit circuit() const { return policy().circuit(); }  // throws for a network
  // The agent's answer: the current theta (method "paper") or the best evaluated one
  // ("restarts"). The search's own state is untouched, so that a finished run can go on.
  Trainable result() const;
  // The mean return of the current theta (result(): of the agent's answer) over `episodes`.
  double evaluate(int episodes, std::uint64_t salt, double* std_out = nullptr) const;
  double evaluate_result(int episodes, std::uint64_t salt, double* std_out = nullptr) const;
  // The salt of the final evaluation: the success criterion's episodes of the agent's answer
  // after its last iteration (train()'s summary; a stop must pass it too).
  static constexpr std::uint64_t kFinalSalt = 1;
  // The seed whose episode_seeds() evaluate(.., salt) uses now: `ncp run --seed` with it
  // repeats that evaluation exactly.
  std::uint64_t evaluation_seed(std::uint64_t salt) const;

 private:
  double evaluate(const Trainable& policy, int episodes, std::uint64_t salt, double* std_out) const;
  // f(theta); a candidate (`incumbent` set) may be rejected early: then -infinity.
  double estimate(std::span<const double> theta, std::optional<double> incumbent = {});
  void start_run();  // symmetry breaking and the first estimate
  std::vector<std::uint64_t> estimate_seeds();
  void new_seed_set();
  // Throws ncp::Error unless `theta` fits the circuit and its bounds (a checkpoint's).
  void check_parameters(std::span<const double> theta, std::string_view what) const;
  void perturbation_step();
  // The candidate of this iteration: the circuit schedule's perturbation, or a network's noise.
  std::vector<double> candidate();
  void after_acceptance();
  void after_stall();                    // Algorithm 1's re-estimate and raised counts
  void adapt_step_scale(bool accepted);  // search.step_success_rate
  void after_evaluation(double evaluation, double evaluation_std);
  // Whether a check of the elite, and a re-check of it on other episodes, are far enough above
  // the threshold to stop on (stop_when_solved).
  bool shows_margin(double score, double spread, int episodes);
  // Whether the final evaluation a stop now would get meets the success criterion.
  bool final_evaluation_passes();
  std::vector<EpisodeResult> run(const Evaluator& evaluator, std::span<const std::uint64_t> seeds,
                                 const RejectionBound& bound = {}) const;
  void perturb(std::vector<double>& theta, int kind, int count, double std);
  // N(0, std) on every projection entry (none when the task uses no projection).
  void perturb_projection(std::vector<double>& theta, double std);
  void add_noise(std::vector<double>& theta, double std);  // N(0, std) on every entry
  void index_circuit_parameters();
  void clip(std::vector<double>& theta) const;
  void record_curve_point(double evaluation);

  Task task_;  // a copy: an agent may outlive the Task it was made from
  // The initial circuit with the task's projection (zeros when it brought none, which every
  // run then draws afresh), or the initial network.
  Trainable base_;
  bool draw_projection_;
  EnvironmentFactory environment_;
  std::shared_ptr<EnvironmentPool> pool_;  // environments reused by all estimates
  RolloutRunner runner_;
  std::uint64_t seed_;
  std::vector<Bounds> bounds_;
  std::array<std::vector<int>, kScheduledKinds> indices_;  // a circuit's parameter indices by kind
  std::vector<int> projection_indices_;
  double now() const;

  Random random_;
  AgentState state_;
  std::function<double()> clock_;  // empty: the steady clock
};

}  // namespace ncp
