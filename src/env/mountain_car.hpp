#pragma once
#include "ncp/environment.hpp"
#include "ncp/random.hpp"

namespace ncp::env {

// Gym 0.10 MountainCarContinuous-v0 (tasks.md section 2).
class MountainCarContinuous final : public Environment {
 public:
  std::string_view name() const override { return "MountainCarContinuous-v0"; }
  Scene scene() const override { return Scene::gym_mountain_car; }
  int observation_size() const override { return 2; }
  std::vector<std::string> observation_names() const override { return {"position", "velocity"}; }
  int action_size() const override { return 1; }
  std::vector<Bounds> observation_bounds() const override { return {{-1.2, 0.6}, {-0.07, 0.07}}; }
  std::vector<Bounds> action_bounds() const override { return {{-1.0, 1.0}}; }
  int time_limit() const override { return 999; }
  void reset(std::uint64_t seed, std::span<double> observation) override;
  StepResult step(std::span<const double> action, std::span<double> observation) override;

  double position = 0;
  double velocity = 0;

 private:
  int steps_ = 0;
};

}  // namespace ncp::env
