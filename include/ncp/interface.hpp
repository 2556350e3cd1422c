#pragma once
// Sensory and motor mappings between an environment's vectors and circuit neurons
// (model.md, paper Eq. 2-5).
#include <span>
#include <string>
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
  std::vector<SensoryChannel> sensory_;
  std::vector<MotorChannel> motor_;
  MappingOptions options_;
  Projection projection_;
  int observation_size_;
  int action_size_;
  std::vector<int> clamped_;
  std::vector<int> motor_neurons_;
};

}  // namespace ncp
