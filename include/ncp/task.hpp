#pragma once
// A task: an environment, the mapping of its vectors onto circuit neurons, the return to
// maximise, and the trainer's settings. Loaded from TOML (docs/task-format.md).
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ncp/interface.hpp"
#include "ncp/policy.hpp"
#include "ncp/search_settings.hpp"
#include "ncp/solver.hpp"

namespace ncp {

struct SensorySpec {
  int observation = 0;  // or, when `projected`, a column of the input projection
  bool projected = false;
  InputTransform transform = InputTransform::identity;
  std::string positive, negative;  // neuron names; negative empty for one-sided
  double lower = -1, upper = 1;
};

struct MotorSpec {
  int action = 0;  // or, when `projected`, a row of the output projection
  bool projected = false;
  std::string positive, negative;
  double lower = -1, upper = 1;
};

// Learned linear maps the task's channels go through (its [projection] table): the circuit
// carries the matrices (Circuit::projection), the task their inner sizes.
struct ProjectionSpec {
  int inputs = 0;   // columns of the input projection (observation size x inputs); 0: none
  int outputs = 0;  // rows of the output projection (outputs x action size); 0: none
  bool used() const { return inputs > 0 || outputs > 0; }
};

// A training-only term added to every step's reward (the environment's return stays apart).
struct ShapingSpec {
  enum class Kind {
    none,
    centering_bonus,  // + scale * (1 - |obs[observation]|) on rewarded steps
    work_bonus,       // + scale * action[action] * obs[observation]: the power of a force
  };
  Kind kind = Kind::none;
  int observation = 0;
  int action = 0;  // work bonus only
  double scale = 0.2;
};

// The name of a shaping kind in task files ("none", "centering_bonus", "work_bonus").
std::string_view to_string(ShapingSpec::Kind kind);

struct ObjectiveSpec {
  int rollouts = 20;  // N
  int filter = 20;    // k: mean of the worst k of N returns
  // No step's training reward is positive (checked on every step): a running return bounds
  // its episode's final return, so early rejection may stop episodes still running.
  bool nonpositive_rewards = false;
  // No episode's training return is above this (checked at every episode's end): an episode
  // still running counts as this much, so early rejection may stop a candidate's episodes
  // before `filter` of them have ended. Infinite: no such bound.
  double max_return = std::numeric_limits<double>::infinity();
};

// A known local optimum of a task: an agent whose final mean return is within `tolerance`
// of `mean` is said to be stuck there, in the words of `meaning`.
struct TrapSpec {
  double mean = 0;
  double tolerance = 0;
  std::string meaning;
};

struct SuccessSpec {
  bool on_environment_return = false;  // else on the training (shaped) return
  double threshold = 0;                // mean return over `episodes` fresh episodes
  int episodes = 100;
  std::vector<TrapSpec> traps;
};

// The trap a final mean return falls in, or nullptr.
const TrapSpec* find_trap(const SuccessSpec& success, double final_mean);

struct Task {
  std::string name;
  std::string description;
  std::string environment;
  std::string circuit = "tw";  // built-in name or a path (relative to the task file)
  int horizon = 1000;
  bool warmup_step = true;  // one discarded policy step on the first observation
  SolverOptions solver;
  MappingOptions mapping;
  std::vector<SensorySpec> sensory;
  std::vector<MotorSpec> motor;
  ProjectionSpec projection;
  ShapingSpec shaping;
  ObjectiveSpec objective;
  SearchSettings search;
  SuccessSpec success;
  std::string source;                  // where it was read from, for messages
  std::vector<std::string> overrides;  // the "key=value" assignments applied to it, in order

  // What the search estimates: the objective, with N and k of search.estimate_rollouts and
  // estimate_filter where the method uses them.
  ObjectiveSpec search_objective() const;
};

// A task file path or a built-in task name. `overrides` are "dotted.key=value" strings
// applied to the TOML before it is read (for example "model.sensory_saturation=true").
Task load_task(std::string_view path_or_name, std::span<const std::string> overrides = {});
Task parse_task(std::string_view toml_text, std::string_view source,
                std::span<const std::string> overrides = {});
std::vector<std::string> builtin_task_names();
std::string builtin_task_text(std::string_view name);  // empty if unknown
// A task file or built-in task as one TOML document with its `base` chain merged in (keys in
// order of name, comments dropped; a circuit file as an absolute path, since a base's is
// relative to the base's file), read back as the same task: `ncp tasks --show T --resolved`.
std::string resolved_task_text(std::string_view path_or_name);

// Resolves neuron names against a circuit; throws ncp::Error naming the task and neuron, and
// when the circuit's projection is missing or has another shape than the task's. A circuit
// with none of the task's neuron names (a generated wiring) gets the channels on its sensory
// and motor neurons in index order, a pair per two-sided channel. `sizes` are those of the
// task's environment (Environment::sizes()), or of whatever system the program steps.
Interface make_interface(const Task& task, const Circuit& circuit, VectorSizes sizes);
// The policy a task makes of a circuit: its mapping, solver options and warm-up rule.
Policy make_policy(const Task& task, const Circuit& circuit, VectorSizes sizes);
// The shape of the projection `task` maps through (empty matrices with their sizes).
Projection projection_shape(const Task& task, VectorSizes sizes);
// `circuit` when it has a projection or the task uses none; else a copy with a zero projection
// of the task's shape, whose entries the trainer draws (search.projection_initial_std).
Circuit with_task_projection(const Task& task, const Circuit& circuit, VectorSizes sizes);
// The task's circuit (its `circuit` entry) when the user gives none.
Circuit load_task_circuit(const Task& task);
// The circuit a user names for a task: empty for the task's own, "trained" for ncp's own
// trained circuit of the task (built in as "trained-TASK"; an error names the tasks that have
// one), else a path or built-in name as load_circuit takes.
Circuit load_circuit_for_task(const Task& task, std::string_view circuit);

}  // namespace ncp
