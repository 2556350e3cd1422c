// The built-in environments as ncp._ncp._Env, under ncp.Env (python/ncp/envs.py).
#include <fmt/format.h>

#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "ncp/environment.hpp"
#include "ncp/error.hpp"
#include "ncp/random.hpp"

namespace ncp::python {
namespace {

py::tuple bounds_arrays(const std::vector<Bounds>& bounds) {
  std::vector<double> low, high;
  for (const auto& b : bounds) {
    low.push_back(b.lower);
    high.push_back(b.upper);
  }
  return py::make_tuple(to_numpy(low), to_numpy(high));
}

const char* scene_name(Scene scene) {
  switch (scene) {
    case Scene::roboschool_pendulum:
      return "roboschool_pendulum";
    case Scene::mujoco_pendulum:
      return "mujoco_pendulum";
    case Scene::rllab_cart_pole:
      return "rllab_cart_pole";
    case Scene::gym_mountain_car:
      return "gym_mountain_car";
    case Scene::rllab_mountain_car:
      return "rllab_mountain_car";
    case Scene::rover:
      return "rover";
    case Scene::half_cheetah:
      return "half_cheetah";
    case Scene::none:
      break;
  }
  return "none";
}

// One built-in environment and where its episode stands.
class Env {
 public:
  explicit Env(const std::string& name)
      : env_(make_environment(name)),
        observation_(static_cast<std::size_t>(env_->observation_size())) {}

  // reset(seed=s) starts the episode C++ code starts with seed s (ncp.episode_seeds gives the
  // seeds of `ncp run`); reset() without a seed takes the next seed of a deterministic sequence.
  py::tuple reset(std::optional<std::uint64_t> seed) {
    if (seed) {
      base_seed_ = *seed;
      resets_ = 0;
    }
    const std::uint64_t episode_seed =
        resets_ == 0 ? base_seed_ : derive_seed(base_seed_, {resets_});
    ++resets_;
    env_->reset(episode_seed, observation_);
    running_ = true;
    return py::make_tuple(to_numpy(observation_), py::dict());
  }

  py::tuple step(const py::object& action) {
    if (!running_)
      throw Error(
          fmt::format("{}: call reset() before step() (and after an episode ends)", env_->name()));
    const auto values =
        to_vector(action, env_->action_size(), fmt::format("{}: action", env_->name()));
    const auto result = env_->step(values, observation_);
    running_ = !(result.terminated || result.truncated);
    return py::make_tuple(to_numpy(observation_), result.reward, result.terminated,
                          result.truncated, py::dict());
  }

  const Environment& environment() const { return *env_; }

 private:
  std::unique_ptr<Environment> env_;
  std::vector<double> observation_;
  std::uint64_t base_seed_ = 0;
  std::uint64_t resets_ = 0;
  bool running_ = false;
};

}  // namespace

void bind_environment(py::module_& m) {
  // The C++ side of ncp.Env (python/ncp/envs.py), which adds the spaces, dtypes, rendering
  // and Gymnasium's attributes.
  py::class_<Env>(m, "_Env", "A built-in environment: reset(seed) and step(action) in float64")
      .def(py::init<const std::string&>(), py::arg("name"))
      .def(
          "reset", [](Env& e, std::optional<std::uint64_t> seed) { return e.reset(seed); },
          py::arg("seed") = py::none(), "-> (observation, info)")
      .def("step", &Env::step, py::arg("action"),
           "-> (observation, reward, terminated, truncated, info)")
      .def_property_readonly("name",
                             [](const Env& e) { return std::string(e.environment().name()); })
      .def_property_readonly(
          "observation_bounds",
          [](const Env& e) { return bounds_arrays(e.environment().observation_bounds()); },
          "(low, high) float64 arrays")
      .def_property_readonly(
          "action_bounds",
          [](const Env& e) { return bounds_arrays(e.environment().action_bounds()); },
          "(low, high) float64 arrays")
      .def_property_readonly(
          "time_limit", [](const Env& e) { return e.environment().time_limit(); },
          "Steps after which the environment truncates (0: none of its own)")
      .def_property_readonly(
          "scene", [](const Env& e) { return scene_name(e.environment().scene()); },
          "What the environment shows (python/ncp/rendering.py draws it)")
      .def_property_readonly(
          "landmarks", [](const Env& e) { return e.environment().landmarks(); },
          "Fixed points of the scene (x, y), e.g. the parking checkpoints");
  m.def(
      "environments",
      [] {
        std::vector<std::pair<std::string, std::string>> out;
        for (const auto& e : environment_list()) out.emplace_back(e.name, e.description);
        return out;
      },
      "(name, description) of every built-in environment");
}

}  // namespace ncp::python
