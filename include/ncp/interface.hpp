#pragma once
// Sensory and motor mappings between an environment's vectors and circuit neurons
// (model.md, paper Eq. 2-5).
#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "ncp/circuit.hpp"

namespace ncp {

enum class InputTransform { identity, arcsin };

struct SensoryChannel {
  int observation = 0;     // index into the observation vector, or into the projected inputs
  bool projected = false;  // reads (observation @ projection.input)[observation]
  InputTransform transform = InputTransform::identity;
  int positive = -1;    // neuron driven by x >= 0
  int negative = -1;    // neuron driven by x < 0; -1 for a one-sided input
  double lower = -1.0;  // x_min < 0 (unused when one-sided)
  double upper = 1.0;   // x_max > 0
};

struct MotorChannel {
  int action = 0;  // index into the action vector, or a row of projection.output when there is one
  int positive = -1;
  int negative = -1;  // -1 for a one-sided output
  double lower = -1.0;
  double upper = 1.0;
};

struct MappingOptions {
  bool saturate = false;      // the paper saturates inputs at -20 mV; the original code does not
  double motor_v_lo = -60.0;  // the paper writes -70; the published circuits use -60
  double motor_v_hi = -20.0;
};

class Interface {
 public:
  // With a `projection.output` every motor channel's `action` names one of its rows, and the
  // actions are the motor outputs times that matrix.
  Interface(std::vector<SensoryChannel> sensory, std::vector<MotorChannel> motor,
            MappingOptions options, int observation_size, int action_size,
            Projection projection = {});

  // The neurons clamped by the inputs, in the order encode() writes their values.
  const std::vector<int>& clamped_neurons() const { return clamped_; }
  void encode(std::span<const double> observation, std::span<double> clamp_values) const;
  // decode() reads the potentials of these neurons only.
  const std::vector<int>& motor_neurons() const { return motor_neurons_; }
  void decode(std::span<const double> potentials, std::span<double> action) const;

  int observation_size() const { return observation_size_; }
  int action_size() const { return action_size_; }
  const std::vector<SensoryChannel>& sensory() const { return sensory_; }
  const std::vector<MotorChannel>& motor() const { return motor_; }
  const MappingOptions& options() const { return options_; }
  const Projection& projection() const { return projection_; }
  // The value channel `c` maps: its observation, or its projected input.
  double sensory_input(const SensoryChannel& c, std::span<const double> observation) const;

  // Paper Eq. 2-3 for one channel: the (positive, negative) potentials.
  static std::pair<double, double> sensory_potentials(const SensoryChannel& channel, double x,
                                                      bool saturate);
  // Paper Eq. 4-5 for one channel.
  static double motor_output(const MotorChannel& channel, double positive_potential,
                             double negative_potential, const MappingOptions& options);

 private:
  double projected_input(const SensoryChannel& c, std::span<const double> observation) const;
  void decode_projected(std::span<const double> potentials, std::span<double> action) const;

  std::vector<SensoryChannel> sensory_;
  std::vector<MotorChannel> motor_;
  MappingOptions options_;
  Projection projection_;
  int observation_size_;
  int action_size_;
  std::vector<int> clamped_;
  std::vector<int> motor_neurons_;
};

// The mappings run for every lane at every environment step: defined here so that they inline
// into the rollout loops.
inline std::pair<double, double> Interface::sensory_potentials(const SensoryChannel& c, double x,
                                                               bool saturate) {
  if (c.transform == InputTransform::arcsin) x = std::asin(std::clamp(x, -1.0, 1.0));
  const auto drive = [saturate](double fraction) {
    if (saturate) fraction = std::min(fraction, 1.0);
    return kRestPotential + 50.0 * fraction;
  };
  if (c.negative < 0) return {drive(x / c.upper), kRestPotential};
  if (x >= 0) return {drive(x / c.upper), kRestPotential};
  return {kRestPotential, drive(x / c.lower)};
}

inline double Interface::sensory_input(const SensoryChannel& c,
                                       std::span<const double> observation) const {
  return c.projected ? projected_input(c, observation) : observation[c.observation];
}

inline void Interface::encode(std::span<const double> observation, std::span<double> clamp) const {
  std::size_t k = 0;
  for (const auto& c : sensory_) {
    const auto [p, n] = sensory_potentials(c, sensory_input(c, observation), options_.saturate);
    clamp[k++] = p;
    if (c.negative >= 0) clamp[k++] = n;
  }
}

inline double Interface::motor_output(const MotorChannel& c, double vp, double vn,
                                      const MappingOptions& o) {
  const auto activation = [&o](double v) {
    return std::clamp((v - o.motor_v_lo) / (o.motor_v_hi - o.motor_v_lo), 0.0, 1.0);
  };
  double y = c.upper * activation(vp);
  if (c.negative >= 0) y += c.lower * activation(vn);
  return y;
}

inline void Interface::decode(std::span<const double> potentials, std::span<double> action) const {
  if (!projection_.output.empty()) return decode_projected(potentials, action);
  std::fill(action.begin(), action.end(), 0.0);
  for (const auto& c : motor_) {
    const double vn = c.negative >= 0 ? potentials[c.negative] : kRestPotential;
    action[c.action] += motor_output(c, potentials[c.positive], vn, options_);
  }
}

}  // namespace ncp
