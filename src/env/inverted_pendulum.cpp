#include "env/inverted_pendulum.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "ncp/error.hpp"
#include "ncp/random.hpp"

namespace ncp::env {

MujocoCartPole::MujocoCartPole(MjModelPtr model)
    : model_(std::move(model)), data_(make_data(*model_)) {}

void MujocoCartPole::set_state(double x, double theta, double x_dot, double theta_dot) {
  mujoco_call([&] {
    mj_resetData(model_.get(), data_.get());
    data_->qpos[0] = x;
    data_->qpos[1] = theta;
    data_->qvel[0] = x_dot;
    data_->qvel[1] = theta_dot;
    mj_forward(model_.get(), data_.get());
  });
}

bool MujocoCartPole::advance(double control, int substeps) {
  data_->ctrl[0] = control;
  const bool stable = step_mujoco(*model_, *data_, substeps);
  const bool finite = std::isfinite(x()) && std::isfinite(theta()) && std::isfinite(x_dot()) &&
                      std::isfinite(theta_dot());
  return finite && stable;
}

// ---- Roboschool ---------------------------------------------------------------------------

std::vector<Bounds> RoboschoolInvertedPendulum::observation_bounds() const {
  const double inf = HUGE_VAL;
  return {{-1, 1}, {-inf, inf}, {-1, 1}, {-1, 1}, {-inf, inf}};
}

void RoboschoolInvertedPendulum::observe(std::span<double> observation) const {
  observation[0] = physics_.x();
  observation[1] = physics_.x_dot();
  observation[2] = std::cos(physics_.theta());
  observation[3] = std::sin(physics_.theta());
  observation[4] = physics_.theta_dot();
}

void RoboschoolInvertedPendulum::reset(std::uint64_t seed, std::span<double> observation) {
  Random random(seed);
  physics_.set_state(0, random.uniform(-0.1, 0.1), 0, 0);
  steps_ = 0;
  observe(observation);
}

StepResult RoboschoolInvertedPendulum::step(std::span<const double> action,
                                            std::span<double> observation) {
  const bool stable = physics_.advance(std::clamp(action[0], -1.0, 1.0), 1);
  ++steps_;
  observe(observation);
  StepResult result;
  result.reward = 1.0;  // also on the terminating step, as in Roboschool
  result.terminated = !stable || std::abs(physics_.theta()) > 0.2;
  result.truncated = !result.terminated && steps_ >= time_limit();
  return result;
}

// ---- Gymnasium v5 -------------------------------------------------------------------------

std::vector<Bounds> InvertedPendulumV5::observation_bounds() const {
  const double inf = HUGE_VAL;
  return {{-1, 1}, {-std::numbers::pi / 2, std::numbers::pi / 2}, {-inf, inf}, {-inf, inf}};
}

void InvertedPendulumV5::observe(std::span<double> observation) const {
  observation[0] = physics_.x();
  observation[1] = physics_.theta();
  observation[2] = physics_.x_dot();
  observation[3] = physics_.theta_dot();
}

void InvertedPendulumV5::reset(std::uint64_t seed, std::span<double> observation) {
  Random random(seed);
  double state[4];
  for (double& s : state) s = random.uniform(-0.01, 0.01);  // qpos then qvel, as Gymnasium
  physics_.set_state(state[0], state[1], state[2], state[3]);
  steps_ = 0;
  observe(observation);
}

StepResult InvertedPendulumV5::step(std::span<const double> action, std::span<double> observation) {
  const bool stable = physics_.advance(std::clamp(action[0], -3.0, 3.0), 2);
  ++steps_;
  observe(observation);
  StepResult result;
  result.terminated = !stable || std::abs(physics_.theta()) > 0.2;
  result.reward = result.terminated ? 0.0 : 1.0;
  result.truncated = !result.terminated && steps_ >= time_limit();
  return result;
}

}  // namespace ncp::env
