#pragma once
// A circuit ready to simulate: the circuit, its clamped (sensory) neurons and the solver
// options, validated once, with each neuron's update rule decided and each synapse filed under
// the neuron its current enters. Immutable, like MuJoCo's mjModel; the potentials are state the
// caller owns. The reference solver, the SIMD engine and the C exporter all compile from a
// Model, so they cannot disagree on what is valid, which neurons integrate or in which order
// the currents are summed.
#include <span>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/solver_options.hpp"

namespace ncp {

enum class NeuronUpdate {
  clamped,     // forced to an input value before every solver step
  held,        // fixed at its held potential (`hold=` in .ncp, `const` in .bnn)
  integrated,  // follows the ODE of model.md
};

// One synapse whose current enters a neuron: its index in Circuit::synapses() and the neuron
// on its other side (the presynaptic neuron; for a bidirectional gap junction seen from its
// source, the target).
struct SynapseInput {
  int synapse;
  int other;
};

class Model {
 public:
  // Throws ncp::Error for options out of range or a clamped neuron not in the circuit. A neuron
  // both clamped and held is clamped.
  Model(Circuit circuit, std::vector<int> clamped, SolverOptions options = {});

  const Circuit& circuit() const { return circuit_; }
  const SolverOptions& options() const { return options_; }
  // The clamped neurons in the order of the values given to each solver step.
  const std::vector<int>& clamped() const { return clamped_; }
  int size() const { return circuit_.size(); }

  NeuronUpdate update(int neuron) const { return update_[static_cast<std::size_t>(neuron)]; }
  bool integrated(int neuron) const { return update(neuron) == NeuronUpdate::integrated; }
  // Held and integrated neurons, each in index order.
  const std::vector<int>& held() const { return held_; }
  const std::vector<int>& integrated_neurons() const { return integrated_; }
  // Every synapse whose current enters `neuron`, in the order of Circuit::synapses() (chemical
  // and gap junctions interleaved as they come; a back end that sums them by kind keeps that
  // order within each kind).
  std::span<const SynapseInput> inputs(int neuron) const;

 private:
  Circuit circuit_;
  SolverOptions options_;
  std::vector<int> clamped_;
  std::vector<NeuronUpdate> update_;
  std::vector<int> held_, integrated_;
  std::vector<int> input_begin_;  // CSR over input_
  std::vector<SynapseInput> input_;
};

}  // namespace ncp
