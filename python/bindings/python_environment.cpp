#include "python_environment.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "ncp/error.hpp"
#include "python_object.hpp"

namespace ncp::python {
namespace {

std::vector<Bounds> space_bounds(const py::object& env, const char* space, const std::string& who) {
  if (!py::hasattr(env, space))
    throw Error(
        fmt::format("{}: has no {} (a Box-like object with low and high arrays)", who, space));
  const py::object box = env.attr(space);
  if (!py::hasattr(box, "low") || !py::hasattr(box, "high"))
    throw Error(fmt::format("{}: {} needs low and high arrays", who, space));
  const auto what = fmt::format("{}: {}", who, space);
  const auto low = to_vector(box.attr("low"), -1, what + ".low", true);
  const auto high =
      to_vector(box.attr("high"), static_cast<long>(low.size()), what + ".high", true);
  if (low.empty()) throw Error(fmt::format("{} is empty", what));
  std::vector<Bounds> bounds;
  for (std::size_t i = 0; i < low.size(); ++i) bounds.push_back({low[i], high[i]});
  return bounds;
}

// Steps after which the environment truncates by itself: `time_limit` or the Gymnasium
// `spec.max_episode_steps`, when present.
int own_time_limit(const py::object& env, const std::string& who) {
  const auto steps = [&](const py::object& value, const char* what) {
    // An int (or numpy integer); not a float, a string or a bool.
    if (!py::isinstance<py::bool_>(value) && PyIndex_Check(value.ptr())) {
      const auto n = py::int_(value);
      if (n >= py::int_(0) && n <= py::int_(std::numeric_limits<int>::max())) return n.cast<int>();
    }
    throw Error(fmt::format("{}: {} must be a whole number of steps (0 or more) or None, got {}",
                            who, what, py::repr(value).cast<std::string>()));
  };
  if (py::hasattr(env, "time_limit") && !env.attr("time_limit").is_none())
    return steps(env.attr("time_limit"), "time_limit");
  if (py::hasattr(env, "spec") && !env.attr("spec").is_none() &&
      py::hasattr(env.attr("spec"), "max_episode_steps") &&
      !env.attr("spec").attr("max_episode_steps").is_none())
    return steps(env.attr("spec").attr("max_episode_steps"), "spec.max_episode_steps");
  return 0;
}

class PythonEnvironment final : public Environment {
 public:
  // Needs the GIL.
  PythonEnvironment(py::object env, std::atomic<bool>* stop)
      : who_(fmt::format("Python environment {}",
                         py::str(py::type::of(env).attr("__name__")).cast<std::string>())),
        observation_bounds_(space_bounds(env, "observation_space", who_)),
        action_bounds_(space_bounds(env, "action_space", who_)),
        time_limit_(own_time_limit(env, who_)),
        env_(std::move(env)),
        stop_(stop) {
    if (!py::hasattr(env_.get(), "reset") || !py::hasattr(env_.get(), "step"))
      throw Error(fmt::format("{}: needs reset(seed=...) and step(action) methods", who_));
  }

  std::string_view name() const override { return who_; }
  int observation_size() const override { return static_cast<int>(observation_bounds_.size()); }
  int action_size() const override { return static_cast<int>(action_bounds_.size()); }
  std::vector<Bounds> observation_bounds() const override { return observation_bounds_; }
  std::vector<Bounds> action_bounds() const override { return action_bounds_; }
  int time_limit() const override { return time_limit_; }

  void reset(std::uint64_t seed, std::span<double> observation) override {
    py::gil_scoped_acquire gil;
    guarded([&] {
      py::object result = env_.get().attr("reset")(py::arg("seed") = seed);
      // Gymnasium returns (observation, info); older code just the observation.
      if (py::isinstance<py::tuple>(result)) result = result.cast<py::tuple>()[0];
      copy_observation(result, observation, "reset()");
    });
  }

  StepResult step(std::span<const double> action, std::span<double> observation) override {
    py::gil_scoped_acquire gil;
    StepResult out;
    guarded([&] {
      const py::object result = env_.get().attr("step")(to_numpy(action));
      if (!py::isinstance<py::tuple>(result))
        throw Error(fmt::format("{}: step() must return a tuple", who_));
      const auto t = result.cast<py::tuple>();
      // Gymnasium: (obs, reward, terminated, truncated, info); old Gym: (obs, reward, done, info).
      if (t.size() != 5 && t.size() != 4)
        throw Error(
            fmt::format("{}: step() returned {} values, expected 5 (obs, reward, "
                        "terminated, truncated, info)",
                        who_, t.size()));
      copy_observation(t[0], observation, "step()");
      out.reward = t[1].cast<double>();
      if (!std::isfinite(out.reward))
        throw Error(fmt::format("{}: step() returned the reward {}, not a finite number", who_,
                                out.reward));
      out.terminated = t[2].cast<bool>();
      out.truncated = t.size() == 5 && t[3].cast<bool>();
    });
    return out;
  }

 private:
  template <class F>
  void guarded(F&& body) {
    try {
      body();
    } catch (const py::cast_error& e) {
      stop_soon();
      throw Error(fmt::format("{}: unexpected return value: {}", who_, e.what()));
    } catch (...) {
      stop_soon();
      throw;
    }
  }
  void stop_soon() {
    if (stop_) *stop_ = true;
  }

  void copy_observation(const py::handle& value, std::span<double> out, const char* method) const {
    const auto values = to_vector(value, static_cast<long>(out.size()),
                                  fmt::format("{}: observation from {}", who_, method));
    std::copy(values.begin(), values.end(), out.begin());
  }

  std::string who_;
  std::vector<Bounds> observation_bounds_, action_bounds_;
  int time_limit_;
  SharedPyObject env_;
  std::atomic<bool>* stop_;
};

}  // namespace

EnvironmentFactory python_environment_factory(const py::object& factory, std::atomic<bool>* stop) {
  if (!PyCallable_Check(factory.ptr()))
    throw Error("env: expected a class or function that makes a new environment");
  const SharedPyObject shared(factory);
  EnvironmentFactory make = [shared, stop]() -> std::unique_ptr<Environment> {
    py::gil_scoped_acquire gil;
    try {
      return std::make_unique<PythonEnvironment>(shared.get()(), stop);
    } catch (...) {
      if (stop) *stop = true;
      throw;
    }
  };
  make();  // errors in the environment's shape now, before any parallel work
  return make;
}

EnvironmentFactory factory_or_default(const py::object& env, std::atomic<bool>* stop) {
  if (env.is_none()) return {};
  return python_environment_factory(env, stop);
}

}  // namespace ncp::python
