#pragma once
// Wiring generators (docs/wiring.md): the layered neural circuit policy of Lechner et al. 2020
// (the ncps library's NCP and AutoNCP wirings), the original release's random circuits and
// fully connected circuits. Every draw comes from ncp::Random seeded by the caller, so a seed
// names one circuit on every platform (not the circuit ncps' numpy draws would give).
#include <cstdint>
#include <string>

#include "ncp/circuit.hpp"

namespace ncp {

// Neuron counts per role. The TW circuit's are the default: 4 sensory, 3 inter, 2 command,
// 2 motor. A task drives sensory neurons (and reads motor neurons) in pairs, one for each sign.
struct RoleSizes {
  int sensory = 4;
  int inter = 3;
  int command = 2;
  int motor = 2;
  int total() const { return sensory + inter + command + motor; }
  bool operator==(const RoleSizes&) const = default;
};

// How generated neurons are named: `tw_when_tw_sized` gives a circuit of the TW circuit's role
// sizes the TW names, roles and order (PVD PLM AVA ... FWD REV), so every built-in task maps
// onto it; otherwise, and with `generic`, S0.., I0.., C0.., M0.. in that order.
enum class NeuronNaming { tw_when_tw_sized, generic };

// Initial values of what the generators make; the trainer starts from them. The neuron
// defaults are the TW circuit's; weights are drawn U(weight.lower, weight.upper), by default
// U(0, 2) as the original release's random circuits (TW's initial weights lie in [0, 2] too):
// with U(0, 1) most generated circuits leave their motor neurons below the tasks' motor range,
// a plateau that the paper's search never leaves (docs/wiring.md).
struct InitialValues {
  double cm = 0.05;
  double gleak = 1.0;
  double vleak = -70.0;
  Bounds weight{0.0, 2.0};
  double sigma = 0.1;
};

// ncps' NCP wiring: sensory -> inter -> command -> motor, with recurrent command synapses.
struct NcpWiringOptions {
  RoleSizes sizes;
  int sensory_fanout = 2;              // distinct inter targets of each sensory neuron
  int inter_fanout = 2;                // distinct command targets of each inter neuron
  int recurrent_command_synapses = 2;  // distinct command -> command pairs
  int motor_fanin = 2;                 // distinct command sources of each motor neuron
  InitialValues initial;
  NeuronNaming naming = NeuronNaming::tw_when_tw_sized;
};

// ncps' AutoNCP: the NCP's sizes and fan-outs from `units` (inter + command + motor neurons,
// ncps' state size) and the number of motor neurons. The default is TW-sized.
struct AutoNcpOptions {
  int units = 7;
  int motor = 2;
  int sensory = 4;        // ncps takes this from the input's width
  double sparsity = 0.5;  // in [0.1, 1], as ncps checks
  InitialValues initial;
  NeuronNaming naming = NeuronNaming::tw_when_tw_sized;
};

// The original release's random circuits (generate_circuits/generate_circuit.py): `synapses`
// synapses, each from any neuron into a non-sensory one, excitatory, inhibitory or a gap
// junction with equal probability, weight U(0, 2). The default is TW's size: 11 neurons, 28
// synapses.
struct RandomCircuitOptions {
  RoleSizes sizes;
  int synapses = 28;
  InitialValues initial;
  NeuronNaming naming = NeuronNaming::tw_when_tw_sized;
};

// Every non-sensory neuron gets a chemical synapse from every neuron (from itself too with
// `self_connections`), excitatory with probability 2/3 as ncps' FullyConnected.
struct FullCircuitOptions {
  RoleSizes sizes;
  bool self_connections = false;
  InitialValues initial;
  NeuronNaming naming = NeuronNaming::tw_when_tw_sized;
};

// The most neurons and synapses a generator makes: a bound on memory and time for any input.
inline constexpr int kMaxGeneratedNeurons = 100000;
inline constexpr long long kMaxGeneratedSynapses = 1000000;

// The NCP options AutoNCP's formulas give. Throws ncp::Error on options ncps refuses.
NcpWiringOptions auto_ncp_options(const AutoNcpOptions& options);

// Each throws ncp::Error naming the option when a size, fan-out or count is impossible (a size
// below 1, a fan-out larger than the layer it picks from, more synapses than distinct pairs)
// or an initial value lies outside the circuit's parameter bounds.
Circuit generate_ncp_wiring(const NcpWiringOptions& options, std::uint64_t seed);
Circuit generate_auto_ncp(const AutoNcpOptions& options, std::uint64_t seed);
Circuit generate_random_circuit(const RandomCircuitOptions& options, std::uint64_t seed);
Circuit generate_full_circuit(const FullCircuitOptions& options, std::uint64_t seed);

// `circuit` (its wiring, polarities and clamps) with every trainable parameter drawn uniformly
// within its bounds: another agent's circuit of the same structure, e.g. to fill the lanes of
// a per-lane batch in benchmarks and tests.
Circuit with_parameters_drawn(const Circuit& circuit, std::uint64_t seed);

}  // namespace ncp
