#include <fmt/format.h>

#include <array>
#include <functional>

#include "env/half_cheetah.hpp"
#include "env/inverted_pendulum.hpp"
#include "env/mountain_car.hpp"
#include "env/parking.hpp"
#include "env/rllab_box2d.hpp"
#include "ncp/environment.hpp"
#include "ncp/error.hpp"

namespace ncp {
namespace {

struct Entry {
  EnvironmentInfo info;
  std::unique_ptr<Environment> (*make)();
};

template <typename T>
std::unique_ptr<Environment> make() {
  return std::make_unique<T>();
}

const auto& registry() {
  static const std::array entries{
      Entry{{"MountainCarContinuous-v0", "Gym 0.10 continuous mountain car (closed form)"},
            &make<env::MountainCarContinuous>},
      Entry{{"RoboschoolInvertedPendulum-v1", "Roboschool inverted pendulum rebuilt on MuJoCo"},
            &make<env::RoboschoolInvertedPendulum>},
      Entry{{"InvertedPendulum-v5", "Gymnasium InvertedPendulum-v5 on MuJoCo"},
            &make<env::InvertedPendulumV5>},
      Entry{{"MountainCar-rllab", "rllab mountain car on a Box2D track"},
            &make<env::MountainCarRllab>},
      Entry{{"CartPole-rllab", "rllab cart-pole balancing on Box2D"}, &make<env::CartPoleRllab>},
      Entry{{"Parking", "the paper's rover parking simulator (float32, deterministic)"},
            &make<env::Parking>},
      Entry{{"HalfCheetah-v5", "Gymnasium HalfCheetah-v5 on MuJoCo"}, &make<env::HalfCheetah>},
      // Gym's v2 is the same environment (model, reward, reset, observation): an alias.
      Entry{{"HalfCheetah-v2", "Gym HalfCheetah-v2: an alias of HalfCheetah-v5 (identical)"},
            []() -> std::unique_ptr<Environment> {
              return std::make_unique<env::HalfCheetah>("HalfCheetah-v2");
            }},
  };
  return entries;
}

}  // namespace

std::unique_ptr<Environment> make_environment(std::string_view name) {
  std::string known;
  for (const auto& e : registry()) {
    if (e.info.name == name) return e.make();
    known += fmt::format("{}{}", known.empty() ? "" : ", ", e.info.name);
  }
  throw Error(fmt::format("unknown environment '{}' (known: {})", name, known));
}

EnvironmentFactory environment_factory(std::string_view name) {
  make_environment(name);  // throws for an unknown name
  return [n = std::string(name)] { return make_environment(n); };
}

std::vector<EnvironmentInfo> environment_list() {
  std::vector<EnvironmentInfo> out;
  for (const auto& e : registry()) out.push_back(e.info);
  return out;
}

}  // namespace ncp
