#pragma once
// Reporting (results.md): the paper's tables and figures from training runs, circuits and
// recorded episodes. Reporting reads what the trainer and the environments produce; neither
// of them knows about it. Pictures are drawn by gnuplot (Debian gnuplot-nox) as PNG and SVG;
// MP4 animations additionally need ffmpeg. A missing tool raises ncp::Error naming the
// package to install.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/rollout.hpp"
#include "ncp/search.hpp"
#include "ncp/task.hpp"

namespace ncp::report {

namespace fs = std::filesystem;

// ---- One recorded closed-loop episode (the CSV written by `ncp trace`) ----
struct Trace {
  int observation_size = 0;
  int action_size = 0;
  std::vector<std::string> neuron_names;
  // One entry per environment step, in order.
  std::vector<int> steps;
  std::vector<std::vector<double>> observations, actions, potentials;
  std::vector<double> rewards, training_rewards;
  int size() const { return static_cast<int>(steps.size()); }
};

Trace record_trace(const Task& task, const Circuit& circuit, std::uint64_t seed,
                   EpisodeResult* result = nullptr);
// A circuit's or a network's episode; a network's columns are its hidden units
// (Network::activation_names).
Trace record_trace(const Task& task, const Trainable& policy, std::uint64_t seed,
                   EpisodeResult* result = nullptr);
// Columns step, obs0.., action0.., reward, training_reward, then one per neuron.
void write_trace(const Trace& trace, const fs::path& path);
Trace read_trace(const fs::path& path);  // throws ncp::Error naming FILE:LINE
// The same as text; `source` names the input in messages ("SOURCE:LINE: what is wrong").
std::string format_trace(const Trace& trace);
Trace parse_trace(std::string_view text, std::string_view source);

// ---- Analysis ----
// Paper Fig. 6: per neuron, V_leak -> 0, its maximum over the episode -> 1, its minimum -> -1
// (linear on each side of V_leak; a side the neuron never reaches stays at 0).
// Result [step][neuron]. Neurons are matched to trace columns by name.
std::vector<std::vector<double>> normalised_potentials(const Trace& trace, const Circuit& circuit);

// tau = C_m / (G_leak + sum of incoming chemical conductances + gap-junction conductances),
// its minimum and maximum over the episode's steps (paper's later Table S7).
struct TimeConstantRange {
  double tau_min = 0, tau_max = 0;
  double conductance_min = 0, conductance_max = 0;  // the denominator
};
std::vector<TimeConstantRange> time_constants(const Trace& trace, const Circuit& circuit,
                                              GapJunctionMode gap_junctions);
// That denominator at every step, [step][neuron] (tau now = C_m / it).
std::vector<std::vector<double>> total_conductances(const Trace& trace, const Circuit& circuit,
                                                    GapJunctionMode gap_junctions);
// Each synapse's current into its target at every step, [step][synapse] (model.md: chemical
// g(v_pre) (E - v_post), gap junction w (v_source - v_target)).
std::vector<std::vector<double>> synapse_currents(const Trace& trace, const Circuit& circuit);

// The learning curves of an ensemble run directory (agent-NN/curve.csv): the evaluation
// column where logged, per iteration: median, minimum and maximum over the agents.
struct EnsembleCurve {
  std::vector<int> iterations;
  std::vector<double> median, min, max;
  std::vector<std::vector<double>> per_agent;  // [agent][point], NaN where missing
};
EnsembleCurve read_ensemble_curve(const fs::path& run_dir);

// ---- Tools and pictures ----
struct Tools {
  fs::path gnuplot, ffmpeg;  // empty when not on PATH
  static Tools find();
  void require_gnuplot() const;  // throws ncp::Error naming the Debian package
};

struct Figure {
  fs::path png, svg;
};

// Each writes STEM.csv (the data), STEM.gp (the script), STEM.png and STEM.svg.
Figure plot_curves(const Tools& tools, const EnsembleCurve& curve, std::string_view title,
                   const fs::path& stem, double reference_line = std::nan(""));
Figure plot_activity(const Tools& tools, const Trace& trace, const Circuit& circuit,
                     const Task& task, const fs::path& stem);
Figure plot_wiring(const Tools& tools, const Circuit& circuit, const fs::path& stem);
Figure plot_time_constants(const Tools& tools, const Circuit& circuit,
                           const std::vector<TimeConstantRange>& taus, const fs::path& stem);

struct FilterStudyPoint {
  int k = 0;
  int run = 0;
  double final_return = 0;
};
Figure plot_filter_study(const Tools& tools, const std::vector<FilterStudyPoint>& points,
                         std::string_view title, const fs::path& stem);

// An animation of the episode drawn from the trace's observations: STEM.gif, and STEM.mp4
// when ffmpeg is present. Knows the scenes of the pendulums, cart-pole, both mountain cars and
// the parking rover; throws ncp::Error for other environments.
struct Animation {
  fs::path gif, mp4;  // mp4 empty without ffmpeg
};
Animation animate_episode(const Tools& tools, const Trace& trace, const Task& task,
                          const fs::path& stem, int max_frames = 150);
bool has_scene(std::string_view environment);

// Writes the files of trace-based figures and the wiring for one circuit on one task:
// trace.csv, activity.*, time-constants.*, wiring.*, episode.gif/mp4, view.html in `dir`.
struct CircuitFigures {
  Trace trace;
  EpisodeResult episode;
  std::vector<TimeConstantRange> taus;
  Figure activity, time_constants, wiring;
  Animation animation;
  fs::path view;                   // the episode viewer's page (write_viewer); empty if not written
  std::vector<std::string> notes;  // what was skipped and why
};
// Records one episode (seed) and draws every per-circuit picture; a missing tool or an
// environment without a scene becomes a note, the data files are written regardless.
CircuitFigures make_circuit_figures(const Tools& tools, const Task& task, const Circuit& circuit,
                                    const fs::path& dir, std::uint64_t seed, int max_frames);

// ---- The episode viewer (docs/viewer.md) ----
// What silencing each neuron and removing each synapse does to the mean return (the JSON of
// `ncp analyze`); `change` = that mean minus the baseline's.
struct NeuronEffect {
  std::string neuron;
  double mean = 0, std = 0, change = 0;
};
struct SynapseEffect {
  std::string source, target;
  SynapseKind kind = SynapseKind::excitatory;
  double mean = 0, std = 0, change = 0;
};
struct Analysis {
  std::string task, circuit;
  int episodes = 0;
  std::uint64_t seed = 0;
  double baseline_mean = 0, baseline_std = 0;
  std::vector<NeuronEffect> neurons;
  std::vector<SynapseEffect> synapses;
};
// Throws ncp::Error naming `source` when the text is not such a file, or names a neuron or
// synapse `circuit` does not have (an analysis of another circuit).
Analysis parse_analysis(std::string_view text, std::string_view source, const Circuit& circuit);
Analysis read_analysis(const fs::path& path, const Circuit& circuit);

// Throws ncp::Error naming `source` unless `trace` can be an episode of `policy` on `task`:
// the same neurons (a network: hidden units) by name and the task's observation and action
// sizes.
void check_trace_matches(const Trace& trace, const Task& task, const Trainable& policy,
                         std::string_view source);

// One self-contained HTML page (scripts, styles and data inline; nothing fetched): the
// episode drawn, the wiring coloured by potentials and currents, every potential over time,
// synchronised on one time axis; for a network policy the episode and its hidden units over
// time (no wiring). `analysis` (may be null; circuits only) adds the importance colouring.
std::string render_viewer(const Task& task, const Trainable& policy, const Trace& trace,
                          const Analysis* analysis, std::string_view title);
// The same written atomically to `path` (never a half-written page).
void write_viewer(const fs::path& path, const Task& task, const Trainable& policy,
                  const Trace& trace, const Analysis* analysis, std::string_view title);

// ---- Reproducing the paper ----
enum class Budget { tiny, quick, full };

struct ReproduceOptions {
  Budget budget = Budget::quick;
  double budget_scale = 1.0;       // multiplies the iterations of the chosen budget
  std::vector<std::string> tasks;  // empty: the paper's five
  fs::path out_dir = "reproduce";
  std::uint64_t seed = 1;
  bool filter_study = true;
  // Where the original release's circuits are (parking_tw_13neurons.bnn: parking's start
  // circuit in the paper's protocol); empty or missing: the built-in circuits.
  fs::path reference_dir;
};

// Runs the experiments, writes OUT/report.html and the data; returns the report's path.
// `log` receives progress lines. Tasks that are not built in are skipped with a note.
fs::path reproduce(const ReproduceOptions& options,
                   const std::function<void(const std::string&)>& log);

std::vector<std::string> paper_tasks();

// ---- Circuits against baseline networks (`ncp compare`, docs/training.md) ----
// One item of `ncp compare --policies`: what to train, and its run directory's name.
struct PolicyItem {
  enum class Source { task_circuit, named_circuit, random_circuit, ncp_wiring, network };
  std::string text;   // as given: "mlp:32,32"
  std::string label;  // "mlp-32-32"
  Source source = Source::task_circuit;
  std::string circuit;  // named_circuit: a built-in name, "trained" or a file
  NetworkSpec network;  // network
};
inline constexpr std::string_view kDefaultPolicies =
    "circuit,circuit:random,circuit:ncp,mlp:8,mlp:32,lstm:8";
// Comma-separated items; a bare size continues the mlp:H before it ("mlp:32,32,lstm:8" is two
// items). Throws ncp::Error naming --policies and the item for a bad or duplicate item.
std::vector<PolicyItem> parse_policy_list(std::string_view text);

struct ComparisonRow {
  std::string label, policy, kind;  // kind: circuit, mlp or lstm
  std::size_t parameters = 0;
  int agents = 0, successful = 0;
  MeanStd final_return, average_over_training;  // over all agents
  // The share of the objective estimates that ran to the end, which average_over_training is
  // over (early rejection stops the others).
  double complete_estimates = 1;
  std::optional<MeanStd> final_return_successful;  // none: no agent succeeded
  std::optional<double> first_success_steps;       // median over the agents that got there
  int reached_threshold = 0;
  double training_seconds = 0, wall_seconds = 0;  // summed over the agents; this invocation
  std::optional<double> step_nanoseconds;         // one control step (none: empty episode)
};
struct Comparison {
  std::string task, method;
  std::uint64_t seed = 1;
  int agents = 0, iterations = 0;
  double success_threshold = 0;
  std::vector<ComparisonRow> rows;
  bool interrupted = false;  // by ComparisonOptions::stop: rows holds the finished policies
};
struct ComparisonOptions {
  std::vector<PolicyItem> policies;
  int agents = 0, iterations = -1;  // the task's
  std::uint64_t seed = 1;
  fs::path out_dir;  // each policy's run goes to out_dir/LABEL
  bool resume = false;
  const std::atomic<bool>* stop = nullptr;
};
// Trains every policy in turn under the same budget (ncp::train); `log` gets a line as each
// starts and ends. Throws ncp::Error naming the policy.
Comparison compare_policies(const Task& task, const ComparisonOptions& options,
                            const std::function<void(const std::string&)>& log);
std::string comparison_markdown(const Comparison& comparison);
// comparison.{csv,json,md} and curves.{csv,gp,png,svg} in `dir`; a figure that cannot be drawn
// (no gnuplot) is a note.
struct ComparisonFiles {
  std::vector<fs::path> written;
  std::vector<std::string> notes;
};
ComparisonFiles write_comparison(const Tools& tools, const Comparison& comparison,
                                 const fs::path& dir);
// Per policy the median of its agents' evaluations and their min-max band.
Figure plot_comparison(const Tools& tools, const std::vector<std::string>& labels,
                       const std::vector<EnsembleCurve>& curves, std::string_view title,
                       const fs::path& stem);

// Base64 of bytes (for pictures inline in the HTML report).
std::string base64(std::string_view bytes);

}  // namespace ncp::report
