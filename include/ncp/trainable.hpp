#pragma once
// What the trainer searches and returns: a circuit, or a baseline network (ncp/network.hpp)
// with the task's channels as its inputs and outputs. Both are a flat parameter vector with
// bounds; the search treats them alike except for how it perturbs them (search.md for circuits,
// the original's baseline scheme for networks, docs/training.md).
#include <filesystem>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/network.hpp"
#include "ncp/task.hpp"

namespace ncp {

class Trainable {
 public:
  Trainable() = default;
  Trainable(Circuit circuit) : policy_(std::move(circuit)) {}  // NOLINT: implicit on purpose
  Trainable(Network network) : policy_(std::move(network)) {}  // NOLINT

  bool is_network() const { return std::holds_alternative<Network>(policy_); }
  // Throw ncp::Error when it holds the other kind.
  const Circuit& circuit() const;
  const Network& network() const;

  std::vector<double> parameters() const;
  void set_parameters(std::span<const double> values);
  std::vector<Bounds> parameter_bounds() const;
  // "circuit (11 neurons, 87 parameters)", "mlp:8 (33 weights)".
  std::string describe() const;
  // What a trace records per step, by name: a circuit's neurons, a network's hidden units
  // (Network::activation_names).
  std::vector<std::string> activity_names() const;

 private:
  std::variant<Circuit, Network> policy_;
};

// The network of `spec` for `task`: one input per sensory channel, one output per motor channel;
// a task that maps through a projection (halfcheetah) gives it the whole observation and action
// vectors instead. Zero weights.
Network make_network(const Task& task, const NetworkSpec& spec, VectorSizes sizes);

// A network stepping a task's environment (the counterpart of ncp::Policy): each sensory
// channel's value (its transform applied) is divided by its bound, x_max above zero and -x_min
// below, so inputs lie in [-1, 1] where a circuit's sensory neurons span their range (clipped
// there when the task saturates its inputs); each output is clipped to [-1, 1] (one-sided
// channel: [0, 1]) and scaled to the channel's bounds, as a motor neuron's activation is.
// A projection task's network reads the raw observation and writes the actions clipped to
// [-1, 1]. No warm-up step: a network has no transient to settle.
class NetworkPolicy {
 public:
  // Throws ncp::Error when the network's sizes are not the task's (make_network's).
  NetworkPolicy(const Task& task, Network network, VectorSizes sizes);
  NetworkPolicy(const NetworkPolicy& other);
  NetworkPolicy& operator=(const NetworkPolicy&) = delete;

  void reset() { runner_.reset(); }
  void step(std::span<const double> observation, std::span<double> action);
  // The hidden activations (NetworkRunner::activations): what a trace records as potentials.
  std::span<const double> potentials() const { return runner_.activations(); }
  const Network& network() const { return network_; }

 private:
  bool raw_;
  std::vector<SensorySpec> sensory_;
  std::vector<MotorSpec> motor_;
  bool saturate_;
  Network network_;
  NetworkRunner runner_;
  std::vector<double> input_, output_;
};

// A policy file: a network file (ncp/network.hpp) or a circuit (.ncp, .bnn: load_circuit).
// Throws ncp::Error naming the file.
Trainable load_trainable(const std::filesystem::path& path);
void save_trainable(const Trainable& policy, const std::filesystem::path& path);

}  // namespace ncp
