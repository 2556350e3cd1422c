// ncp.Task: task files and built-in tasks, read-only from Python (change them with overrides).
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "ncp/error.hpp"
#include "ncp/task.hpp"

namespace ncp::python {
namespace {

py::dict sensory_dict(const SensorySpec& s) {
  py::dict d;
  d["observation"] = s.observation;
  d["projected"] = s.projected;  // `observation` is then a column of the input projection
  d["transform"] = s.transform == InputTransform::arcsin ? "arcsin" : "identity";
  d["positive"] = s.positive;
  d["negative"] = s.negative.empty() ? py::object(py::none()) : py::str(s.negative);
  d["lower"] = s.lower;
  d["upper"] = s.upper;
  return d;
}

py::dict motor_dict(const MotorSpec& s) {
  py::dict d;
  d["action"] = s.action;
  d["projected"] = s.projected;  // `action` is then a row of the output projection
  d["positive"] = s.positive;
  d["negative"] = s.negative.empty() ? py::object(py::none()) : py::str(s.negative);
  d["lower"] = s.lower;
  d["upper"] = s.upper;
  return d;
}

}  // namespace

void bind_task(py::module_& m) {
  py::class_<Task>(m, "Task", "A task: environment, mapping, objective and trainer settings")
      .def_readonly("name", &Task::name)
      .def_readonly("description", &Task::description)
      .def_readonly("environment", &Task::environment)
      .def_readonly("circuit", &Task::circuit, "Its circuit: a built-in name or a path")
      .def_readonly("horizon", &Task::horizon)
      .def_readonly("warmup_step", &Task::warmup_step)
      .def_readonly("source", &Task::source)
      .def_property_readonly("dt", [](const Task& t) { return t.solver.dt; })
      .def_property_readonly("unfolds", [](const Task& t) { return t.solver.unfolds; })
      .def_property_readonly("sensory_saturation", [](const Task& t) { return t.mapping.saturate; })
      .def_property_readonly("motor_v_lo", [](const Task& t) { return t.mapping.motor_v_lo; })
      .def_property_readonly("motor_v_hi", [](const Task& t) { return t.mapping.motor_v_hi; })
      .def_property_readonly("sensory",
                             [](const Task& t) {
                               py::list out;
                               for (const auto& s : t.sensory) out.append(sensory_dict(s));
                               return out;
                             })
      .def_property_readonly("motor",
                             [](const Task& t) {
                               py::list out;
                               for (const auto& s : t.motor) out.append(motor_dict(s));
                               return out;
                             })
      .def_property_readonly(
          "projection",
          [](const Task& t) {
            py::dict d;
            d["inputs"] = t.projection.inputs;
            d["outputs"] = t.projection.outputs;
            return d;
          },
          "Sizes of the learned projections the channels go through (0: none)")
      .def_property_readonly("rollouts", [](const Task& t) { return t.objective.rollouts; })
      .def_property_readonly("filter", [](const Task& t) { return t.objective.filter; })
      .def_property_readonly("iterations", [](const Task& t) { return t.search.iterations; })
      .def_property_readonly("agents", [](const Task& t) { return t.search.agents; })
      .def_property_readonly("success_threshold", [](const Task& t) { return t.success.threshold; })
      .def_property_readonly("success_episodes", [](const Task& t) { return t.success.episodes; })
      .def(
          "load_circuit",
          [](const Task& t, const std::string& circuit) {
            return load_circuit_for_task(t, circuit);
          },
          py::arg("circuit") = "",
          "The task's own circuit (no argument), ncp's trained one ('trained'), or a file or "
          "built-in name")
      .def("__repr__",
           [](const Task& t) { return "<ncp.Task '" + t.name + "' on " + t.environment + ">"; });
  m.def(
      "_load_task",
      [](const std::string& path_or_name, const std::vector<std::string>& overrides) {
        return load_task(path_or_name, overrides);
      },
      py::arg("path_or_name"), py::arg("overrides"));
  m.def(
      "_parse_task",
      [](const std::string& text, const std::string& source,
         const std::vector<std::string>& overrides) { return parse_task(text, source, overrides); },
      py::arg("text"), py::arg("source"), py::arg("overrides"));
  m.def("tasks", &builtin_task_names, "The names of the built-in tasks");
  m.def(
      "task_text",
      [](const std::string& name, bool resolved) {
        if (resolved) return resolved_task_text(name);
        auto text = builtin_task_text(name);
        if (text.empty())
          throw Error(fmt::format("task_text: no built-in task '{}' (built-ins: {})", name,
                                  fmt::join(builtin_task_names(), ", ")));
        return text;
      },
      py::arg("name"), py::kw_only(), py::arg("resolved") = false,
      "A built-in task's TOML text; resolved=True: the task (also a task file) as one document "
      "with its base tasks merged in, as `ncp tasks --show NAME --resolved`");
}

}  // namespace ncp::python
