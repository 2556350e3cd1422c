#pragma once
// Cart-pole "inverted pendulum" environments on MuJoCo: Roboschool's (tasks.md section 1)
// and Gymnasium's InvertedPendulum-v5. Each instance owns its mjData; the mjModel is shared.
#include "env/mujoco_model.hpp"
#include "ncp/environment.hpp"

namespace ncp::env {

// The state both variants simulate: a cart on a slider and a pole on a hinge.
class MujocoCartPole {
 public:
  explicit MujocoCartPole(MjModelPtr model);

  double x() const { return data_->qpos[0]; }
  double theta() const { return data_->qpos[1]; }
  double x_dot() const { return data_->qvel[0]; }
  double theta_dot() const { return data_->qvel[1]; }
  double time() const { return data_->time; }
  const mjModel& model() const { return *model_; }

  void set_state(double x, double theta, double x_dot, double theta_dot);
  // Sets the control and runs `substeps` physics steps; false if MuJoCo found the state
  // unstable (it then resets mjData, so the caller must end the episode).
  bool advance(double control, int substeps);

 private:
  MjModelPtr model_;
  MjDataPtr data_;
};

// What both pendulum environments share: the MuJoCo cart-pole, one action, the 1000-step
// limit and a step counter.
class MujocoPendulum : public Environment {
 public:
  int action_size() const override { return 1; }
  int time_limit() const override { return 1000; }
  const MujocoCartPole& physics() const { return physics_; }
  MujocoCartPole& physics() { return physics_; }

 protected:
  explicit MujocoPendulum(std::string_view model_path) : physics_(embedded_model(model_path)) {}
  MujocoCartPole physics_;
  int steps_ = 0;
};

// RoboschoolInvertedPendulum-v1: observation [x, x_dot, cos theta, sin theta, theta_dot],
// reward 1 on every step, done when |theta| > 0.2, limit 1000 steps.
class RoboschoolInvertedPendulum final : public MujocoPendulum {
 public:
  static constexpr const char* kModelPath = "models/invpend-roboschool.xml";
  RoboschoolInvertedPendulum() : MujocoPendulum(kModelPath) {}
  std::string_view name() const override { return "RoboschoolInvertedPendulum-v1"; }
  Scene scene() const override { return Scene::roboschool_pendulum; }
  int observation_size() const override { return 5; }
  std::vector<std::string> observation_names() const override {
    return {"x", "x_dot", "cos_theta", "sin_theta", "theta_dot"};
  }
  std::vector<Bounds> observation_bounds() const override;
  std::vector<Bounds> action_bounds() const override { return {{-1.0, 1.0}}; }
  void reset(std::uint64_t seed, std::span<double> observation) override;
  StepResult step(std::span<const double> action, std::span<double> observation) override;
  void observe(std::span<double> observation) const;
};

// Gymnasium InvertedPendulum-v5: observation [x, theta, x_dot, theta_dot], 2 RK4 steps of
// 0.02 s per step, reward 1 while alive and 0 on the terminating step, limit 1000 steps.
class InvertedPendulumV5 final : public MujocoPendulum {
 public:
  static constexpr const char* kModelPath = "models/invpend-v5.xml";
  InvertedPendulumV5() : MujocoPendulum(kModelPath) {}
  std::string_view name() const override { return "InvertedPendulum-v5"; }
  Scene scene() const override { return Scene::mujoco_pendulum; }
  int observation_size() const override { return 4; }
  std::vector<std::string> observation_names() const override {
    return {"x", "theta", "x_dot", "theta_dot"};
  }
  std::vector<Bounds> observation_bounds() const override;
  std::vector<Bounds> action_bounds() const override { return {{-3.0, 3.0}}; }
  void reset(std::uint64_t seed, std::span<double> observation) override;
  StepResult step(std::span<const double> action, std::span<double> observation) override;
  void observe(std::span<double> observation) const;
};

}  // namespace ncp::env
