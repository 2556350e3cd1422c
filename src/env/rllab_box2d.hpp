#pragma once
// rllab's Box2D environments (tasks.md sections 3 and 4) on Debian's Box2D 2.4.1: mountain car
// on a curved track and cart-pole balancing. Each instance owns its own b2World.
#include <memory>

#include "ncp/environment.hpp"

class b2World;
class b2Body;

namespace ncp::env {

// rllab's world settings: gravity (0, -10), steps of 0.05 s, 8 velocity and 3 position
// iterations (warm starting and continuous physics on, Box2D's defaults).
class Box2dWorld {
 public:
  static constexpr float kTimeStep = 0.05f;
  Box2dWorld();
  ~Box2dWorld();
  Box2dWorld(const Box2dWorld&) = delete;
  Box2dWorld& operator=(const Box2dWorld&) = delete;
  b2World& world() { return *world_; }
  void step();

 private:
  std::unique_ptr<b2World> world_;
};

// What both rllab environments share: one action in [-1, 1], no time limit of their own, a
// Box2D world rebuilt on every reset, and a cart.
class RllabBox2dEnvironment : public Environment {
 public:
  ~RllabBox2dEnvironment() override;
  int action_size() const override { return 1; }
  std::vector<Bounds> action_bounds() const override { return {{-1.0, 1.0}}; }
  int time_limit() const override { return 0; }
  // The cart body after a reset (for tests).
  const b2Body& cart() const { return *cart_; }

 protected:
  RllabBox2dEnvironment();
  std::unique_ptr<Box2dWorld> world_;
  b2Body* cart_ = nullptr;  // owned by the world
};

// rllab MountainCarEnv: a box cart pushed along its own axis on y = 1 - cos(pi x / 2).
// Observation [x, x_dot]; reward -1 + y after each step; done at x >= 0.6 or |x| >= 2.
class MountainCarRllab final : public RllabBox2dEnvironment {
 public:
  MountainCarRllab();
  std::string_view name() const override { return "MountainCar-rllab"; }
  Scene scene() const override { return Scene::rllab_mountain_car; }
  int observation_size() const override { return 2; }
  std::vector<std::string> observation_names() const override { return {"x", "x_dot"}; }
  std::vector<Bounds> observation_bounds() const override;
  void reset(std::uint64_t seed, std::span<double> observation) override;
  StepResult step(std::span<const double> action, std::span<double> observation) override;

  // The track height under x (world frame).
  static double track_height(double x);
  // Resets to the initial state with the given cart x velocity.
  void reset_with_velocity(double x_velocity, std::span<double> observation);

 private:
  void build_world();
  void observe(std::span<double> observation) const;
};

// rllab CartpoleEnv: a cart on a prismatic joint with a free pole. Observation
// [x, x_dot, theta, theta_dot] (theta counter-clockwise); reward
// (1 - done) * (10 - (1 - cos theta) - 1e-5 F^2); done at |x| > 2.4 or |theta| > 0.2.
class CartPoleRllab final : public RllabBox2dEnvironment {
 public:
  static constexpr double kForceScale = 10.0;  // N per unit action
  CartPoleRllab();
  std::string_view name() const override { return "CartPole-rllab"; }
  Scene scene() const override { return Scene::rllab_cart_pole; }
  int observation_size() const override { return 4; }
  std::vector<std::string> observation_names() const override {
    return {"x", "x_dot", "theta", "theta_dot"};
  }
  std::vector<Bounds> observation_bounds() const override;
  void reset(std::uint64_t seed, std::span<double> observation) override;
  StepResult step(std::span<const double> action, std::span<double> observation) override;

  // Resets to the initial state with this cart position/velocity and pole angle/rate.
  void reset_to(double x, double x_dot, double theta, double theta_dot,
                std::span<double> observation);
  const b2Body& pole() const { return *pole_; }

 private:
  void build_world();
  void observe(std::span<double> observation) const;

  b2Body* pole_ = nullptr;  // owned by the world
};

}  // namespace ncp::env
