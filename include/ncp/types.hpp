#pragma once
// The few types shared across modules: a closed interval, the sizes of an environment's
// vectors, and the names of a circuit's neuron roles, synapse kinds and parameter kinds. A leaf
// header, so that an environment (which knows nothing of circuits) or a search setting can use them
// without the circuit.

namespace ncp {

enum class Role { sensory, inter, command, motor };
enum class SynapseKind { excitatory, inhibitory, gap_junction };
enum class ParameterKind { weight, sigma, vleak, gleak, cm, projection };
// The kinds the trainer's perturbation schedule counts (search.md: weight to cm). Entries of a
// learned projection are not counted: every one is perturbed every iteration.
inline constexpr int kScheduledKinds = 5;

struct Bounds {
  double lower;
  double upper;
  bool contains(double v) const { return v >= lower && v <= upper; }
};

// What a mapping needs to know of an environment: the lengths of its observation and action
// vectors (Environment::sizes(), or given by a program that steps its own system).
struct VectorSizes {
  int observation = 0;
  int action = 0;
};

}  // namespace ncp
