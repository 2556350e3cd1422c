// ncp.train: the C++ trainer with the GIL released; progress callbacks and Python
// environments take it back while they run.
#include <fmt/format.h>
#include <tbb/global_control.h>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <exception>
#include <mutex>
#include <optional>

#include "bindings.hpp"
#include "ncp/error.hpp"
#include "ncp/search.hpp"
#include "python_environment.hpp"
#include "python_object.hpp"

namespace ncp::python {
namespace {

// Hands the trainer's progress reports (from any worker thread) to a Python callback. A
// callback returning False, an exception in it, or Ctrl-C stops the run soon, with its
// checkpoints consistent; the exception is raised once train() has returned.
class ProgressRelay {
 public:
  ProgressRelay(const py::object& callback, std::atomic<bool>& stop)
      : callback_(callback.is_none() ? SharedPyObject() : SharedPyObject(callback)), stop_(stop) {}

  void operator()(const Progress& p) {
    // One call at a time, as documented: the GIL alone does not ensure it (a callback that
    // prints or sleeps releases the GIL, and another worker's call starts). The lock is taken
    // before the GIL, never while holding it, so a thread waiting for it holds nothing another
    // thread needs.
    std::lock_guard calls(call_mutex_);
    py::gil_scoped_acquire gil;
    if (stop_) return;
    try {
      // Ctrl-C only reaches Python in the main thread; it is one of the trainer's workers.
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (callback_ && callback_.get()(p).is(py::bool_(false))) stop_ = true;
    } catch (...) {
      std::lock_guard lock(mutex_);
      if (!error_) error_ = std::current_exception();
      stop_ = true;
    }
  }

  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  SharedPyObject callback_;
  std::atomic<bool>& stop_;
  std::mutex mutex_;
  std::mutex call_mutex_;
  std::exception_ptr error_;
};

TrainResult train_binding(const Task& task, const PolicyArgument& circuit, int agents,
                          int iterations, int threads, std::uint64_t seed,
                          const std::optional<std::filesystem::path>& out, bool resume,
                          const py::object& env, const py::object& progress) {
  // The C++ options use 0 and -1 for "the task's"; anything below is a mistake.
  if (agents < 0)
    throw Error(fmt::format("train: agents must be at least 0 (0: the task's), got {}", agents));
  if (iterations < -1)
    throw Error(
        fmt::format("train: iterations must be at least 0 (-1: the task's), got {}", iterations));
  if (threads < 0) throw Error("train: threads must be at least 0 (0: all cores)");
  if (resume && !out) throw Error("train: resume=True needs out=DIR");
  std::atomic<bool> stop{false};
  TrainOptions options;
  options.agents = agents;
  options.iterations = iterations;
  options.seed = seed;
  if (out) options.out_dir = *out;
  options.resume = resume;
  options.environment = factory_or_default(env, &stop);
  options.stop = &stop;
  const Trainable initial = policy_or_task_circuit(task, circuit);
  ProgressRelay relay(progress, stop);
  TrainResult result;
  {
    py::gil_scoped_release release;
    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0)
      limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    static_cast<std::size_t>(threads));
    result = train(task, initial, options, std::ref(relay));
  }
  relay.rethrow();
  return result;
}

py::object policy_object_of(const Trainable& policy) {
  if (policy.is_network()) return py::cast(policy.network());
  return py::cast(policy.circuit());
}

py::object policy_object(const AgentResult& r) {
  return policy_object_of(r.policy);
}

void bind_results(py::module_& m) {
  py::class_<Progress>(m, "Progress", "One progress report of one agent")
      .def_readonly("agent", &Progress::agent)
      .def_readonly("iteration", &Progress::iteration)
      .def_readonly("iterations", &Progress::iterations)
      .def_readonly("objective", &Progress::objective)
      .def_readonly("last_evaluation", &Progress::last_evaluation, "NaN before the first")
      .def_readonly("restarts", &Progress::restarts, "Restarts of the search so far")
      .def_readonly("stopped_solved", &Progress::stopped_solved,
                    "Stopped before its budget, solved (stop_when_solved)")
      .def_readonly("queued", &Progress::queued,
                    "A resumed agent's state from its checkpoint, before a thread reaches it")
      .def("__repr__", [](const Progress& p) {
        return "Progress(agent=" + std::to_string(p.agent) +
               ", iteration=" + std::to_string(p.iteration) + "/" + std::to_string(p.iterations) +
               ", objective=" + std::to_string(p.objective) + ")";
      });
  py::class_<MeanStd>(m, "MeanStd")
      .def_readonly("mean", &MeanStd::mean)
      .def_readonly("std", &MeanStd::std)
      .def("__repr__", [](const MeanStd& s) {
        return "MeanStd(mean=" + std::to_string(s.mean) + ", std=" + std::to_string(s.std) + ")";
      });
  py::class_<AgentResult>(m, "AgentResult")
      .def_readonly("agent", &AgentResult::agent)
      .def_property_readonly(
          "circuit", [](const AgentResult& r) { return r.policy.circuit(); },
          "The trained circuit (an error for a network policy)")
      .def_property_readonly("policy", &policy_object, "The trained Circuit or Network")
      .def_readonly("final_mean", &AgentResult::final_mean)
      .def_readonly("final_std", &AgentResult::final_std)
      .def_readonly(
          "average_over_training", &AgentResult::average_over_training,
          "Running mean of the plain mean of the N returns of every complete estimate (Table 2)")
      .def_readonly("average_objective_over_training",
                    &AgentResult::average_objective_over_training,
                    "Running mean of the worst-k objective of every complete estimate")
      .def_readonly("success", &AgentResult::success)
      .def_readonly("trap", &AgentResult::trap,
                    "The task's known local optimum the agent ended in, or None")
      .def_readonly("iterations", &AgentResult::iterations)
      .def_readonly("restarts", &AgentResult::restarts)
      .def_readonly("stopped_solved", &AgentResult::stopped_solved,
                    "Stopped before its budget, solved (stop_when_solved)")
      .def_property_readonly(
          "first_success_iteration",
          [](const AgentResult& r) -> std::optional<int> {
            if (r.first_success_iteration < 0) return std::nullopt;
            return r.first_success_iteration;
          },
          "Iteration of the first evaluation at the success threshold, or None")
      .def_readonly("environment_steps", &AgentResult::environment_steps)
      .def_readonly("objective_estimates", &AgentResult::estimates)
      .def_readonly("rejected_early", &AgentResult::rejected_early,
                    "Estimates stopped early by search.early_rejection");
  py::class_<TrainResult>(m, "TrainResult")
      .def_readonly("agents", &TrainResult::agents)
      .def_readonly("success_rate", &TrainResult::success_rate)
      .def_readonly("final_return", &TrainResult::final_return,
                    "Over the successful agents; None when none succeeded")
      .def_readonly("average_over_training", &TrainResult::average_over_training,
                    "Over the successful agents (Table 2); None when none succeeded")
      .def_readonly("average_objective_over_training",
                    &TrainResult::average_objective_over_training)
      .def_readonly("best_agent", &TrainResult::best_agent)
      .def_readonly("interrupted", &TrainResult::interrupted)
      .def_property_readonly(
          "best_circuit",
          [](const TrainResult& r) { return r.agents.at(r.best_agent).policy.circuit(); })
      .def_property_readonly(
          "best_policy",
          [](const TrainResult& r) { return policy_object(r.agents.at(r.best_agent)); },
          "The best agent's Circuit or Network")
      .def("__repr__", [](const TrainResult& r) {
        return "<ncp.TrainResult " + std::to_string(r.agents.size()) + " agents, success rate " +
               std::to_string(r.success_rate) + (r.interrupted ? ", interrupted" : "") + ">";
      });
}

// What `ncp train --out DIR --resume` without TASK reads from DIR/run.json.
py::dict recorded_run(const std::filesystem::path& dir) {
  const auto r = read_recorded_run(dir);
  py::dict run;
  run["task"] = r.task_source;
  run["overrides"] = r.overrides;
  run["policy"] = policy_object_of(r.initial);
  run["seed"] = r.seed;
  run["agents"] = r.agents;
  run["iterations"] = r.iterations;
  return run;
}

}  // namespace

void bind_train(py::module_& m) {
  bind_results(m);
  m.def("_recorded_run", &recorded_run, py::arg("out"));
  m.def("_train", &train_binding, py::arg("task"), py::arg("circuit"), py::arg("agents"),
        py::arg("iterations"), py::arg("threads"), py::arg("seed"), py::arg("out"),
        py::arg("resume"), py::arg("env"), py::arg("progress"));
}

}  // namespace ncp::python
