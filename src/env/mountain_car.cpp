#include "env/mountain_car.hpp"

#include <algorithm>
#include <cmath>

namespace ncp::env {

void MountainCarContinuous::reset(std::uint64_t seed, std::span<double> observation) {
  Random random(seed);
  position = random.uniform(-0.6, -0.4);
  velocity = 0;
  steps_ = 0;
  observation[0] = position;
  observation[1] = velocity;
}

StepResult MountainCarContinuous::step(std::span<const double> action,
                                       std::span<double> observation) {
  const double force = std::clamp(action[0], -1.0, 1.0);
  velocity += 0.0015 * force - 0.0025 * std::cos(3 * position);
  velocity = std::clamp(velocity, -0.07, 0.07);
  position += velocity;
  position = std::clamp(position, -1.2, 0.6);
  if (position == -1.2 && velocity < 0) velocity = 0;
  ++steps_;
  StepResult result;
  result.terminated = position >= 0.45;
  result.reward = (result.terminated ? 100.0 : 0.0) - 0.1 * action[0] * action[0];
  result.truncated = !result.terminated && steps_ >= time_limit();
  observation[0] = position;
  observation[1] = velocity;
  return result;
}

}  // namespace ncp::env
