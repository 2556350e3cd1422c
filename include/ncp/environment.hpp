#pragma once
// Control environments behind one interface. An environment knows nothing of circuits;
// every instance is independent, so many can step side by side in threads.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ncp/types.hpp"

namespace ncp {

// What an episode of an environment looks like, so that reports can draw it from the
// observations (`ncp plot animation`): each environment names its own scene.
enum class Scene {
  none,
  roboschool_pendulum,  // cart and pole; observations x, ., cos(theta), sin(theta), ...
  mujoco_pendulum,      // cart and pole; observations x, theta, ...
  rllab_cart_pole,      // cart and pole; observations x, ., theta, ...
  gym_mountain_car,     // a car on y = 0.45 sin(3 x) + 0.55; observations x, v
  rllab_mountain_car,   // a car on y = 1 - cos(pi x / 2); observations x, v
  rover,                // a vehicle in the plane; observations x, y, heading; landmarks()
  half_cheetah,         // planar runner; observations rootz, rooty, 6 joint angles, 9 velocities
};

struct StepResult {
  double reward = 0;
  bool terminated = false;  // the task ended (goal reached, pole fell, ...)
  bool truncated = false;   // the environment's own time limit
};

class Environment {
 public:
  virtual ~Environment() = default;
  virtual std::string_view name() const = 0;
  virtual int observation_size() const = 0;
  virtual int action_size() const = 0;
  VectorSizes sizes() const { return {observation_size(), action_size()}; }
  // What each observation is ("x", "theta_dot", ...), for legends and tables; empty when the
  // environment does not say.
  virtual std::vector<std::string> observation_names() const { return {}; }
  virtual std::vector<Bounds> observation_bounds() const = 0;
  virtual std::vector<Bounds> action_bounds() const = 0;
  // Steps after which the environment truncates by itself (0: no limit of its own).
  virtual int time_limit() const = 0;
  virtual Scene scene() const { return Scene::none; }
  // Fixed points of the scene (x, y), e.g. the parking task's checkpoints.
  virtual std::vector<std::array<double, 2>> landmarks() const { return {}; }

  // Starts an episode; the same seed gives the same initial state.
  virtual void reset(std::uint64_t seed, std::span<double> observation) = 0;
  virtual StepResult step(std::span<const double> action, std::span<double> observation) = 0;
};

// Makes fresh, independent instances of one environment (built-in or user-defined).
using EnvironmentFactory = std::function<std::unique_ptr<Environment>()>;

// Environments of one factory kept for reuse. Making a MuJoCo or Box2D environment allocates
// (an mjData, a b2World); an episode depends only on its reset seed, so an environment can
// serve episode after episode (tests check this for every built-in one). Thread-safe.
class EnvironmentPool {
 public:
  // An environment of the pool for the lease's lifetime (given back when it ends).
  class Lease {
   public:
    explicit Lease(EnvironmentPool& pool) : pool_(pool), env_(pool.acquire()) {}
    ~Lease() { pool_.release(std::move(env_)); }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Environment& operator*() const { return *env_; }
    Environment* operator->() const { return env_.get(); }

   private:
    EnvironmentPool& pool_;
    std::unique_ptr<Environment> env_;
  };

  explicit EnvironmentPool(EnvironmentFactory factory);
  // A free environment, or a new one.
  std::unique_ptr<Environment> acquire();
  void release(std::unique_ptr<Environment> environment);
  Lease borrow() { return Lease(*this); }
  const EnvironmentFactory& factory() const { return factory_; }

 private:
  EnvironmentFactory factory_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<Environment>> free_;
};

struct EnvironmentInfo {
  std::string_view name;
  std::string_view description;
};

// The built-in environments; throws ncp::Error for an unknown name, listing the known ones.
std::unique_ptr<Environment> make_environment(std::string_view name);
std::vector<EnvironmentInfo> environment_list();
EnvironmentFactory environment_factory(std::string_view name);  // validates the name now

}  // namespace ncp
