#pragma once
// Which neurons and synapses a circuit policy needs (`ncp analyze`): the task's return with
// each neuron silenced and each synapse removed, on the same episodes, and how strongly each
// action answers a small change of each neuron's potential along an episode.
#include <cstdint>
#include <string>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/report.hpp"
#include "ncp/rollout.hpp"
#include "ncp/task.hpp"

namespace ncp {

// A copy of `circuit` in which `neuron` is held at its leak potential (its resting point when
// nothing drives it). A sensory neuron is also cut from its input: the channel drives a new
// unconnected neuron instead, so `task` is rewritten to match.
struct Ablated {
  Task task;
  Circuit circuit;
};
Ablated with_neuron_silenced(const Task& task, const Circuit& circuit, int neuron);
// A copy without synapse `synapse` (its weight 0: no current, chemical or gap junction).
Circuit without_synapse(const Circuit& circuit, int synapse);

struct AblationEffect {
  int index = 0;        // the neuron or the synapse
  ReturnStats returns;  // over the episodes, with it silenced or removed
  double change = 0;    // returns.mean - the intact circuit's mean
};

struct Ablation {
  int episodes = 0;
  std::uint64_t seed = 0;
  bool environment_return = false;  // which return: the task's success criterion's
  ReturnStats intact;
  std::vector<AblationEffect> neurons, synapses;
};

// Every neuron and every synapse in turn, each on the same `episodes` episodes (common seeds
// from `seed`) as the intact circuit.
Ablation ablate(const Task& task, const Circuit& circuit, int episodes, std::uint64_t seed);

// Per step of one episode, d action / d potential of every neuron before the step, by central
// differences of +-`epsilon` mV through one policy step on the reference solver (clamped
// neurons are overwritten by their inputs, so theirs is 0). Units: action per mV.
struct Sensitivity {
  int steps = 0, actions = 0, neurons = 0;
  std::vector<double> values;          // [step][action][neuron]
  std::vector<double> mean_magnitude;  // [action][neuron]: mean |d action / d potential|
  double at(int step, int action, int neuron) const {
    return values[(static_cast<std::size_t>(step) * actions + action) * neurons + neuron];
  }
};
Sensitivity action_sensitivity(const Task& task, const Circuit& circuit, std::uint64_t seed,
                               double epsilon = 0.01);

// Names for a synapse in tables: "SRC -> TGT (excitatory)".
std::string synapse_label(const Circuit& circuit, int synapse);

// The analysis as one JSON document (docs/analysis.md; `ncp view --analysis` reads it).
std::string ablation_json(const Task& task, const Circuit& circuit, std::string_view circuit_name,
                          const Ablation& ablation, const Sensitivity& sensitivity,
                          std::uint64_t sensitivity_seed);

namespace report {
// STEM-neurons.csv, STEM-synapses.csv and a two-panel bar figure of the changes of the return.
Figure plot_ablation(const Tools& tools, const Circuit& circuit, const Ablation& ablation,
                     const fs::path& stem);
}  // namespace report

}  // namespace ncp
