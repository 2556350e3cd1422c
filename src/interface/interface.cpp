#include "ncp/interface.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ncp/error.hpp"

namespace ncp {

Interface::Interface(std::vector<SensoryChannel> sensory, std::vector<MotorChannel> motor,
                     MappingOptions options, int observation_size, int action_size)
    : sensory_(std::move(sensory)),
      motor_(std::move(motor)),
      options_(options),
      observation_size_(observation_size),
      action_size_(action_size) {
  for (const auto& s : sensory_) {
    if (s.observation < 0 || s.observation >= observation_size_)
      throw Error(fmt::format("sensory channel reads observation {}, but there are only {}",
                              s.observation, observation_size_));
    if (!(s.upper > 0) || (s.negative >= 0 && !(s.lower < 0)))
      throw Error(fmt::format("sensory bounds of observation {} must satisfy lower < 0 < upper",
                              s.observation));
    for (int neuron : {s.positive, s.negative}) {
      if (neuron < 0) continue;
      if (std::find(clamped_.begin(), clamped_.end(), neuron) != clamped_.end())
        throw Error(fmt::format("neuron {} is driven by two sensory inputs", neuron));
      clamped_.push_back(neuron);
    }
  }
  for (const auto& m : motor_) {
    if (m.action < 0 || m.action >= action_size_)
      throw Error(fmt::format("motor channel writes action {}, but there are only {}", m.action,
                              action_size_));
    if (!(options_.motor_v_hi > options_.motor_v_lo))
      throw Error("motor potential range must satisfy v_lo < v_hi");
    for (int neuron : {m.positive, m.negative})
      if (neuron >= 0) motor_neurons_.push_back(neuron);
  }
}

std::pair<double, double> Interface::sensory_potentials(const SensoryChannel& c, double x,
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

void Interface::encode(std::span<const double> observation, std::span<double> clamp) const {
  std::size_t k = 0;
  for (const auto& c : sensory_) {
    const auto [p, n] = sensory_potentials(c, observation[c.observation], options_.saturate);
    clamp[k++] = p;
    if (c.negative >= 0) clamp[k++] = n;
  }
}

double Interface::motor_output(const MotorChannel& c, double vp, double vn,
                               const MappingOptions& o) {
  const auto activation = [&o](double v) {
    return std::clamp((v - o.motor_v_lo) / (o.motor_v_hi - o.motor_v_lo), 0.0, 1.0);
  };
  double y = c.upper * activation(vp);
  if (c.negative >= 0) y += c.lower * activation(vn);
  return y;
}

void Interface::decode(std::span<const double> potentials, std::span<double> action) const {
  std::fill(action.begin(), action.end(), 0.0);
  for (const auto& c : motor_) {
    const double vn = c.negative >= 0 ? potentials[c.negative] : kRestPotential;
    action[c.action] += motor_output(c, potentials[c.positive], vn, options_);
  }
}

}  // namespace ncp
