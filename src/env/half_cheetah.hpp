#pragma once
// HalfCheetah on MuJoCo (spec/tasks.md, "Beyond the paper's five tasks"): Gymnasium's
// HalfCheetah-v5, also registered as Gym's HalfCheetah-v2, which is the same environment
// (docs/environments.md lists the evidence). Each instance owns its mjData; the mjModel is
// shared.
#include <span>

#include "env/mujoco_model.hpp"
#include "ncp/environment.hpp"

namespace ncp::env {

// The planar cheetah: 9 joints (rootx, rootz, rooty, then bthigh, bshin, bfoot, fthigh,
// fshin, ffoot), 6 torque motors on the last six.
class MujocoCheetah {
 public:
  static constexpr int kJoints = 9;
  static constexpr int kMotors = 6;
  explicit MujocoCheetah(MjModelPtr model);

  std::span<const double> qpos() const { return {data_->qpos, kJoints}; }
  std::span<const double> qvel() const { return {data_->qvel, kJoints}; }
  std::span<const double> ctrl() const { return {data_->ctrl, kMotors}; }
  double time() const { return data_->time; }
  const mjModel& model() const { return *model_; }

  void set_state(std::span<const double> qpos, std::span<const double> qvel);
  // Sets the controls as given (MuJoCo clamps them to ctrlrange, the model's ctrllimited) and
  // runs `substeps` physics steps; false if the state became unstable or not finite. mjData
  // is then reset to qpos0 (by MuJoCo, or here), and the caller must end the episode.
  bool advance(std::span<const double> controls, int substeps);

 private:
  bool finite() const;
  MjModelPtr model_;
  MjDataPtr data_;
};

// Observation (17): qpos[1:] = rootz, rooty, bthigh, bshin, bfoot, fthigh, fshin, ffoot, then
// qvel (rootx first). Action (6): the motor controls in [-1, 1]. Reward: the forward velocity
// (rootx after the step minus before, over dt = 5 x 0.01 s) minus 0.1 sum(a^2) of the action as
// given; no termination (except an unstable simulation); truncated after 1000 steps.
class HalfCheetah final : public Environment {
 public:
  static constexpr const char* kModelPath = "models/half-cheetah.xml";
  static constexpr int kFrameSkip = 5;
  static constexpr double kControlCostWeight = 0.1;
  static constexpr double kResetNoise = 0.1;

  // `name`: "HalfCheetah-v5" or its alias "HalfCheetah-v2" (a string with static storage).
  explicit HalfCheetah(std::string_view name = "HalfCheetah-v5");
  std::string_view name() const override { return name_; }
  Scene scene() const override { return Scene::half_cheetah; }
  int observation_size() const override { return 17; }
  std::vector<std::string> observation_names() const override;
  int action_size() const override { return MujocoCheetah::kMotors; }
  std::vector<Bounds> observation_bounds() const override;
  std::vector<Bounds> action_bounds() const override;
  int time_limit() const override { return 1000; }
  void reset(std::uint64_t seed, std::span<double> observation) override;
  StepResult step(std::span<const double> action, std::span<double> observation) override;

  // Seconds per environment step (Gymnasium's dt).
  double dt() const { return kFrameSkip * physics_.model().opt.timestep; }
  const MujocoCheetah& physics() const { return physics_; }
  MujocoCheetah& physics() { return physics_; }
  void observe(std::span<double> observation) const;

 private:
  std::string_view name_;
  MujocoCheetah physics_;
  int steps_ = 0;
};

}  // namespace ncp::env
