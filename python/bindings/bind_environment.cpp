// ncp.Env: the built-in environments with the Gymnasium conventions.
#include <fmt/format.h>

#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "ncp/environment.hpp"
#include "ncp/error.hpp"
#include "ncp/random.hpp"

namespace ncp::python {
namespace {

py::object make_box(const std::vector<Bounds>& bounds) {
  std::vector<double> low, high;
  for (const auto& b : bounds) {
    low.push_back(b.lower);
    high.push_back(b.upper);
  }
  return py::module_::import("ncp.spaces").attr("Box")(to_numpy(low), to_numpy(high));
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
  py::class_<Env>(m, "Env", "A built-in environment with the Gymnasium reset/step conventions")
      .def(py::init<const std::string&>(), py::arg("name"))
      .def(
          "reset",
          [](Env& e, std::optional<std::uint64_t> seed, const py::object& /*options*/) {
            return e.reset(seed);
          },
          py::kw_only(), py::arg("seed") = py::none(), py::arg("options") = py::none(),
          "-> (observation, info)")
      .def("step", &Env::step, py::arg("action"),
           "-> (observation, reward, terminated, truncated, info)")
      .def("close", [](Env&) {})
      .def_property_readonly("name",
                             [](const Env& e) { return std::string(e.environment().name()); })
      .def_property_readonly(
          "observation_space",
          [](const Env& e) { return make_box(e.environment().observation_bounds()); })
      .def_property_readonly("action_space",
                             [](const Env& e) { return make_box(e.environment().action_bounds()); })
      .def_property_readonly(
          "time_limit", [](const Env& e) { return e.environment().time_limit(); },
          "Steps after which the environment truncates (0: none of its own)")
      .def_property_readonly("unwrapped", [](py::object self) { return self; })
      .def("__repr__",
           [](const Env& e) { return fmt::format("<ncp.Env {}>", e.environment().name()); });
  m.def(
      "make", [](const std::string& name) { return Env(name); }, py::arg("name"),
      "A built-in environment by name (see environments())");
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
