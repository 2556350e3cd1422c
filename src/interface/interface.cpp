#include "ncp/interface.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ncp/error.hpp"

namespace ncp {

namespace {

void check_projection_shape(const Projection& p, int observation_size, int action_size) {
  if (!p.input.empty() && p.input.rows != observation_size)
    throw Error(fmt::format("the input projection has {} rows, but there are {} observations",
                            p.input.rows, observation_size));
  if (!p.output.empty() && p.output.cols != action_size)
    throw Error(fmt::format("the output projection has {} columns, but there are {} actions",
                            p.output.cols, action_size));
}

}  // namespace

Interface::Interface(std::vector<SensoryChannel> sensory, std::vector<MotorChannel> motor,
                     MappingOptions options, int observation_size, int action_size,
                     Projection projection)
    : sensory_(std::move(sensory)),
      motor_(std::move(motor)),
      options_(options),
      projection_(std::move(projection)),
      observation_size_(observation_size),
      action_size_(action_size) {
  check_projection_shape(projection_, observation_size_, action_size_);
  for (const auto& s : sensory_) {
    if (s.projected && (s.observation < 0 || s.observation >= projection_.input.cols))
      throw Error(fmt::format("sensory channel reads projected input {}, but there are only {}",
                              s.observation, projection_.input.cols));
    if (!s.projected && (s.observation < 0 || s.observation >= observation_size_))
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
  const bool projected = !projection_.output.empty();
  const int outputs = projected ? projection_.output.rows : action_size_;
  for (const auto& m : motor_) {
    if (m.action < 0 || m.action >= outputs)
      throw Error(fmt::format("motor channel writes {} {}, but there are only {}",
                              projected ? "projected output" : "action", m.action, outputs));
    if (!(options_.motor_v_hi > options_.motor_v_lo))
      throw Error("motor potential range must satisfy v_lo < v_hi");
    for (int neuron : {m.positive, m.negative})
      if (neuron >= 0) motor_neurons_.push_back(neuron);
  }
}

double Interface::projected_input(const SensoryChannel& c,
                                  std::span<const double> observation) const {
  double x = 0;
  for (int i = 0; i < observation_size_; ++i)
    x += observation[i] * projection_.input.at(i, c.observation);
  return x;
}

// Linear, so each output's row can be added as it comes: action = outputs @ out.
void Interface::decode_projected(std::span<const double> potentials,
                                 std::span<double> action) const {
  std::fill(action.begin(), action.end(), 0.0);
  const Matrix& out = projection_.output;
  for (const auto& c : motor_) {
    const double vn = c.negative >= 0 ? potentials[c.negative] : kRestPotential;
    const double y = motor_output(c, potentials[c.positive], vn, options_);
    for (int a = 0; a < action_size_; ++a) action[a] += y * out.at(c.action, a);
  }
}

}  // namespace ncp
