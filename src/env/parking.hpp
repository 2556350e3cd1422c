#pragma once
// The paper's rover parking simulator (tasks.md section 5): deterministic, in float32 like
// the original, with delayed velocity commands and a reward for following checkpoints.
#include <deque>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "ncp/environment.hpp"

namespace ncp::env {

struct Checkpoint {
  float t = 0, x = 0, y = 0;
  std::optional<float> theta;  // when given, the heading error is part of the reward
};
using Trajectory = std::vector<Checkpoint>;

// Lines "t x y [theta]"; '#' comments and blank lines are skipped. Throws ncp::Error naming
// `source` and the line for anything else, and for times that decrease.
Trajectory parse_trajectory(std::string_view text, std::string_view source);
// The paper's reference trajectory (tasks/parking-checkpoints.dat), parsed once.
std::shared_ptr<const Trajectory> reference_trajectory();

// The rover's kinematics with actuator delay and limited acceleration.
class Rover {
 public:
  static constexpr float kDt = 0.01f;
  static constexpr int kSubsteps = 10;

  void reset();
  // Queues the command for action (a_lin, a_ang) and runs kSubsteps substeps.
  void step(float a_lin, float a_ang);

  float x = 0, y = 0, theta = 0;
  float v = 0, v_want = 0, w = 0, w_want = 0;
  float t = 0;

 private:
  struct Command {
    float due;
    float value;
  };
  void substep();
  std::deque<Command> linear_, angular_;
};

// Observation [x, y, theta, start]; action [linear, angular] in [-1, 1]. The episode ends
// when every checkpoint has been reached in time (no time limit of its own).
class Parking final : public Environment {
 public:
  explicit Parking(std::shared_ptr<const Trajectory> trajectory = reference_trajectory());
  std::string_view name() const override { return "Parking"; }
  Scene scene() const override { return Scene::rover; }
  std::vector<std::array<double, 2>> landmarks() const override;
  int observation_size() const override { return 4; }
  std::vector<std::string> observation_names() const override {
    return {"x", "y", "theta", "start"};
  }
  int action_size() const override { return 2; }
  std::vector<Bounds> observation_bounds() const override;
  std::vector<Bounds> action_bounds() const override { return {{-1, 1}, {-1, 1}}; }
  int time_limit() const override { return 0; }
  void reset(std::uint64_t seed, std::span<double> observation) override;
  StepResult step(std::span<const double> action, std::span<double> observation) override;

  const Rover& rover() const { return rover_; }
  static constexpr double kStartDelay = 3.0;  // seconds until the start signal shows

 private:
  void observe(std::span<double> observation) const;

  std::shared_ptr<const Trajectory> trajectory_;
  Rover rover_;
  std::size_t next_checkpoint_ = 0;
  int steps_ = 0;  // the start signal's clock (the rover's float32 t drifts)
};

}  // namespace ncp::env
