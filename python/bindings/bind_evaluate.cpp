// ncp.evaluate / ncp.trace: episodes of a circuit on a task, on the C++ engine, GIL released.
#include <pybind11/stl.h>

#include <memory>
#include <optional>

#include "bindings.hpp"
#include "ncp/error.hpp"
#include "ncp/rollout.hpp"
#include "python_environment.hpp"

namespace ncp::python {
namespace {

// What `ncp run --json` prints, as one object.
struct Evaluation {
  ReturnStats training, environment;
  std::vector<double> returns, environment_returns;
  std::vector<int> steps;
  int terminated = 0;
  double threshold = 0;
  bool success = false;
};

Evaluation evaluate(const Task& task, const PolicyArgument& circuit, int episodes,
                    std::uint64_t seed, const py::object& env, int threads) {
  if (episodes < 1) throw Error("evaluate: episodes must be at least 1");
  const auto limit = limit_threads(threads, "evaluate");
  const Evaluator evaluator(task, policy_or_task_circuit(task, circuit), factory_or_default(env));
  std::vector<EpisodeResult> results;
  {
    py::gil_scoped_release release;
    results = evaluator.episodes(episode_seeds(seed, episodes));
  }
  Evaluation e;
  e.returns = training_returns(results);
  e.environment_returns = environment_returns(results);
  e.training = summarize(e.returns);
  e.environment = summarize(e.environment_returns);
  for (const auto& r : results) {
    e.steps.push_back(r.steps);
    e.terminated += r.terminated;
  }
  e.threshold = task.success.threshold;
  const double criterion =
      task.success.on_environment_return ? e.environment.mean : e.training.mean;
  e.success = criterion >= e.threshold;
  return e;
}

// One episode with every step recorded (the reference solver, as `ncp simulate` does).
py::dict trace(const Task& task, const PolicyArgument& circuit, std::uint64_t seed,
               const py::object& env) {
  const Evaluator evaluator(task, policy_or_task_circuit(task, circuit), factory_or_default(env));
  std::vector<double> observations, actions, rewards, potentials;
  EpisodeResult result;
  {
    py::gil_scoped_release release;
    result = evaluator.reference_episode(seed, [&](const StepRecord& r) {
      observations.insert(observations.end(), r.observation.begin(), r.observation.end());
      actions.insert(actions.end(), r.action.begin(), r.action.end());
      rewards.push_back(r.reward);
      potentials.insert(potentials.end(), r.potentials.begin(), r.potentials.end());
    });
  }
  const auto rows = static_cast<py::ssize_t>(rewards.size());
  const auto matrix = [rows](const std::vector<double>& flat) {
    auto array = to_numpy(flat);
    return array.reshape({rows, rows > 0 ? static_cast<py::ssize_t>(flat.size()) / rows : 0});
  };
  py::dict d;
  d["observations"] = matrix(observations);
  d["actions"] = matrix(actions);
  d["rewards"] = to_numpy(rewards);
  d["potentials"] = matrix(potentials);
  d["return"] = result.training_return;
  d["environment_return"] = result.environment_return;
  d["steps"] = result.steps;
  d["terminated"] = result.terminated;
  return d;
}

}  // namespace

void bind_evaluate(py::module_& m) {
  py::class_<ReturnStats>(m, "ReturnStats")
      .def_readonly("mean", &ReturnStats::mean)
      .def_readonly("std", &ReturnStats::std)
      .def_readonly("min", &ReturnStats::min)
      .def_readonly("max", &ReturnStats::max)
      .def("__repr__", [](const ReturnStats& s) {
        return "ReturnStats(mean=" + std::to_string(s.mean) + ", std=" + std::to_string(s.std) +
               ")";
      });
  py::class_<Evaluation>(m, "Evaluation", "The result of evaluate(), as `ncp run --json`")
      .def_property_readonly("mean", [](const Evaluation& e) { return e.training.mean; })
      .def_property_readonly("std", [](const Evaluation& e) { return e.training.std; })
      .def_property_readonly("min", [](const Evaluation& e) { return e.training.min; })
      .def_property_readonly("max", [](const Evaluation& e) { return e.training.max; })
      .def_readonly("environment_return", &Evaluation::environment)
      .def_property_readonly("returns", [](const Evaluation& e) { return to_numpy(e.returns); })
      .def_property_readonly("environment_returns",
                             [](const Evaluation& e) { return to_numpy(e.environment_returns); })
      .def_readonly("steps", &Evaluation::steps)
      .def_readonly("terminated", &Evaluation::terminated)
      .def_readonly("success_threshold", &Evaluation::threshold)
      .def_readonly("success", &Evaluation::success)
      .def("__repr__", [](const Evaluation& e) {
        return "<ncp.Evaluation mean " + std::to_string(e.training.mean) + " over " +
               std::to_string(e.returns.size()) + " episodes>";
      });
  m.def("_evaluate", &evaluate, py::arg("task"), py::arg("circuit"), py::arg("episodes"),
        py::arg("seed"), py::arg("env"), py::arg("threads"));
  m.def("_trace", &trace, py::arg("task"), py::arg("circuit"), py::arg("seed"), py::arg("env"));
  m.def(
      "episode_seeds",
      [](std::uint64_t seed, int count) {
        if (count < 0) throw Error("episode_seeds: count must be at least 0");
        return episode_seeds(seed, count);
      },
      py::arg("seed"), py::arg("count"), "The per-episode seeds `ncp run --seed SEED` uses");
}

}  // namespace ncp::python
