// A task's policy, circuit or network: the parameter vector the trainer searches, and a network's
// connection to the task's channels (the circuit's is mapping.cpp's Interface).
#include "ncp/trainable.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"

namespace ncp {

const Circuit& Trainable::circuit() const {
  if (is_network())
    throw Error(fmt::format("expected a circuit, got a {} network", to_string(network().spec())));
  return std::get<Circuit>(policy_);
}

const Network& Trainable::network() const {
  if (!is_network()) throw Error("expected a network policy, got a circuit");
  return std::get<Network>(policy_);
}

std::vector<double> Trainable::parameters() const {
  if (is_network()) {
    const auto p = network().parameters();
    return {p.begin(), p.end()};
  }
  return circuit().parameters();
}

void Trainable::set_parameters(std::span<const double> values) {
  std::visit([values](auto& p) { p.set_parameters(values); }, policy_);
}

std::vector<Bounds> Trainable::parameter_bounds() const {
  if (is_network()) return std::vector<Bounds>(network().parameter_count(), kNetworkWeightBounds);
  std::vector<Bounds> bounds;
  for (const auto& p : circuit().parameter_layout()) bounds.push_back(p.bounds);
  return bounds;
}

std::string Trainable::describe() const {
  if (is_network())
    return fmt::format("{} ({} weights)", to_string(network().spec()), network().parameter_count());
  return fmt::format("circuit ({} neurons, {} parameters)", circuit().size(),
                     circuit().parameter_layout().size());
}

std::vector<std::string> Trainable::activity_names() const {
  if (is_network()) return network().activation_names();
  std::vector<std::string> names;
  for (const auto& n : circuit().neurons()) names.push_back(n.name);
  return names;
}

Network make_network(const Task& task, const NetworkSpec& spec, VectorSizes sizes) {
  if (task.projection.used()) return Network(spec, sizes.observation, sizes.action);
  if (task.sensory.empty() || task.motor.empty())
    throw Error(
        fmt::format("task {}: a network policy needs at least one sensory and one motor "
                    "channel",
                    task.name));
  return Network(spec, static_cast<int>(task.sensory.size()), static_cast<int>(task.motor.size()));
}

namespace {

// A channel's value over its bound: [-1, 1] where the sensory neurons span their range.
double scaled_input(const SensorySpec& c, double x, bool saturate) {
  if (c.transform == InputTransform::arcsin) x = std::asin(std::clamp(x, -1.0, 1.0));
  const double scaled = x >= 0 || c.negative.empty() ? x / c.upper : -x / c.lower;
  return saturate ? std::clamp(scaled, -1.0, 1.0) : scaled;
}

// A network output as the channel's action, as a motor neuron's activation in [0, 1] scales
// the channel's bound.
double scaled_output(const MotorSpec& c, double y) {
  if (c.negative.empty()) return c.upper * std::clamp(y, 0.0, 1.0);
  y = std::clamp(y, -1.0, 1.0);
  return y >= 0 ? c.upper * y : -c.lower * y;
}

}  // namespace

NetworkPolicy::NetworkPolicy(const Task& task, Network network, VectorSizes sizes)
    : raw_(task.projection.used()),
      sensory_(task.sensory),
      motor_(task.motor),
      saturate_(task.mapping.saturate),
      network_(std::move(network)),
      runner_(network_),
      input_(static_cast<std::size_t>(network_.inputs())),
      output_(static_cast<std::size_t>(network_.outputs())) {
  const Network want = make_network(task, network_.spec(), sizes);
  if (want.inputs() != network_.inputs() || want.outputs() != network_.outputs())
    throw Error(fmt::format(
        "task {}: the network has {} inputs and {} outputs; the task's "
        "channels need {} and {}",
        task.name, network_.inputs(), network_.outputs(), want.inputs(), want.outputs()));
  for (const auto& c : sensory_)
    if (!raw_ && c.observation >= sizes.observation)
      throw Error(
          fmt::format("task {}: sensory observation {} is beyond the environment's {} "
                      "observations",
                      task.name, c.observation, sizes.observation));
  for (const auto& c : motor_)
    if (!raw_ && c.action >= sizes.action)
      throw Error(fmt::format("task {}: motor action {} is beyond the environment's {} actions",
                              task.name, c.action, sizes.action));
}

NetworkPolicy::NetworkPolicy(const NetworkPolicy& other)
    : raw_(other.raw_),
      sensory_(other.sensory_),
      motor_(other.motor_),
      saturate_(other.saturate_),
      network_(other.network_),
      runner_(network_),  // its own runner, stepping its own copy of the network
      input_(other.input_),
      output_(other.output_) {}

void NetworkPolicy::step(std::span<const double> observation, std::span<double> action) {
  if (raw_) {
    runner_.step(observation, action);
    for (double& a : action) a = std::clamp(a, -1.0, 1.0);
    return;
  }
  for (std::size_t i = 0; i < sensory_.size(); ++i)
    input_[i] = scaled_input(sensory_[i], observation[sensory_[i].observation], saturate_);
  runner_.step(input_, output_);
  std::fill(action.begin(), action.end(), 0.0);
  for (std::size_t i = 0; i < motor_.size(); ++i)
    action[motor_[i].action] += scaled_output(motor_[i], output_[i]);
}

Trainable load_trainable(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec) && is_network_text(read_text_file(path)))
    return load_network(path);
  return load_circuit(path.string());
}

void save_trainable(const Trainable& policy, const std::filesystem::path& path) {
  if (policy.is_network())
    save_network(policy.network(), path);
  else
    save_circuit(policy.circuit(), path);
}

}  // namespace ncp
