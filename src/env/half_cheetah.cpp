#include "env/half_cheetah.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ncp/error.hpp"
#include "ncp/random.hpp"

namespace ncp::env {

// ---- physics -----------------------------------------------------------------------------

MujocoCheetah::MujocoCheetah(MjModelPtr model)
    : model_(std::move(model)), data_(make_data(*model_)) {
  // The spans above and the observation layout assume the model's shape.
  if (model_->nq != kJoints || model_->nv != kJoints || model_->nu != kMotors)
    throw Error(fmt::format("the cheetah model has nq {}, nv {}, nu {} (expected 9, 9, 6)",
                            model_->nq, model_->nv, model_->nu));
}

void MujocoCheetah::set_state(std::span<const double> qpos, std::span<const double> qvel) {
  mujoco_call([&] {
    mj_resetData(model_.get(), data_.get());  // also clears the warning counters
    for (int i = 0; i < kJoints; ++i) {
      data_->qpos[i] = qpos[static_cast<std::size_t>(i)];
      data_->qvel[i] = qvel[static_cast<std::size_t>(i)];
    }
    mj_forward(model_.get(), data_.get());
  });
}

bool MujocoCheetah::finite() const {
  const auto is_finite = [](double v) { return std::isfinite(v); };
  return std::ranges::all_of(qpos(), is_finite) && std::ranges::all_of(qvel(), is_finite);
}

bool MujocoCheetah::advance(std::span<const double> controls, int substeps) {
  for (int i = 0; i < kMotors; ++i) data_->ctrl[i] = controls[static_cast<std::size_t>(i)];
  const bool stable = step_mujoco(*model_, *data_, substeps);
  if (!finite()) {
    // MuJoCo resets mjData for the bad states it flags; do the same for one it has not
    // checked yet (the last substep's), so that the final observation is finite.
    mujoco_call([&] {
      mj_resetData(model_.get(), data_.get());
      mj_forward(model_.get(), data_.get());
    });
    return false;
  }
  return stable;
}

// ---- environment -------------------------------------------------------------------------

HalfCheetah::HalfCheetah(std::string_view name)
    : name_(name), physics_(embedded_model(kModelPath)) {}

// qpos without rootx, then qvel (observe() below).
std::vector<std::string> HalfCheetah::observation_names() const {
  return {"rootz",     "rooty",     "bthigh",     "bshin",     "bfoot",     "fthigh",
          "fshin",     "ffoot",     "rootx_dot",  "rootz_dot", "rooty_dot", "bthigh_dot",
          "bshin_dot", "bfoot_dot", "fthigh_dot", "fshin_dot", "ffoot_dot"};
}

std::vector<Bounds> HalfCheetah::observation_bounds() const {
  // As Gymnasium's observation space: the joint limits are soft, so no angle is bounded.
  return std::vector<Bounds>(17, Bounds{-HUGE_VAL, HUGE_VAL});
}

std::vector<Bounds> HalfCheetah::action_bounds() const {
  const mjModel& m = physics_.model();
  std::vector<Bounds> bounds;
  for (int i = 0; i < MujocoCheetah::kMotors; ++i)
    bounds.push_back({m.actuator_ctrlrange[2 * i], m.actuator_ctrlrange[2 * i + 1]});
  return bounds;
}

void HalfCheetah::observe(std::span<double> observation) const {
  const auto qpos = physics_.qpos(), qvel = physics_.qvel();
  std::copy(qpos.begin() + 1, qpos.end(), observation.begin());  // rootx is not observed
  std::copy(qvel.begin(), qvel.end(), observation.begin() + (MujocoCheetah::kJoints - 1));
}

void HalfCheetah::reset(std::uint64_t seed, std::span<double> observation) {
  // Gymnasium's reset_model (and Gym v2's): all of qpos uniform, then all of qvel normal.
  Random random(seed);
  double qpos[MujocoCheetah::kJoints], qvel[MujocoCheetah::kJoints];
  const mjModel& m = physics_.model();
  for (int i = 0; i < MujocoCheetah::kJoints; ++i)
    qpos[i] = m.qpos0[i] + random.uniform(-kResetNoise, kResetNoise);
  for (double& v : qvel) v = kResetNoise * random.normal();  // init_qvel is zero
  physics_.set_state(qpos, qvel);
  steps_ = 0;
  observe(observation);
}

StepResult HalfCheetah::step(std::span<const double> action, std::span<double> observation) {
  const double x_before = physics_.qpos()[0];
  const bool stable = physics_.advance(action, kFrameSkip);
  const double x_after = physics_.qpos()[0];
  ++steps_;
  observe(observation);
  // Gym and Gymnasium charge the action as given, not the clamped control MuJoCo applies.
  double control_cost = 0;
  for (double a : action.first(MujocoCheetah::kMotors)) control_cost += a * a;
  StepResult result;
  result.reward = (x_after - x_before) / dt() - kControlCostWeight * control_cost;
  // The cheetah never terminates in Gym; a blown-up simulation has no meaningful next state
  // (MuJoCo has put it back to qpos0), so no forward velocity either.
  result.terminated = !stable;
  if (!stable) result.reward = -kControlCostWeight * control_cost;
  result.truncated = !result.terminated && steps_ >= time_limit();
  return result;
}

}  // namespace ncp::env
