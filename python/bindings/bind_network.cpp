// ncp.Network: the baseline policies of `ncp train --policy` (MLP, LSTM): load, save, weights.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <string>

#include "bindings.hpp"
#include "ncp/error.hpp"
#include "ncp/files.hpp"
#include "ncp/network.hpp"
#include "ncp/trainable.hpp"
#include "python_environment.hpp"

namespace ncp::python {
namespace {

std::vector<std::string> parameter_names(const Network& n) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < n.parameter_count(); ++i) names.push_back(n.parameter_name(i));
  return names;
}

}  // namespace

Trainable policy_or_task_circuit(const Task& task, const PolicyArgument& policy) {
  if (!policy) return load_task_circuit(task);
  return std::visit([](const auto& p) { return Trainable(p); }, *policy);
}

void bind_network(py::module_& m) {
  py::class_<Network>(m, "Network",
                      "A baseline policy network (docs/network-format.md): mlp or lstm, its "
                      "weights one flat vector")
      .def(py::init([](const std::string& spec, int inputs, int outputs) {
             return Network(parse_network_spec(spec), inputs, outputs);
           }),
           py::arg("spec"), py::arg("inputs"), py::arg("outputs"),
           "A network of ``spec`` (\"mlp:8\", \"mlp:32,32\", \"mlp\", \"lstm:8\") with zero "
           "weights")
      .def_static(
          "load", [](const std::filesystem::path& path) { return load_network(path); },
          py::arg("path"), "A network file, as ncp train writes (agent-NN/network.json)")
      .def(
          "save",
          [](const Network& n, const std::filesystem::path& path) { save_network(n, path); },
          py::arg("path"))
      .def_property_readonly("spec", [](const Network& n) { return to_string(n.spec()); })
      .def_property_readonly("inputs", &Network::inputs)
      .def_property_readonly("outputs", &Network::outputs)
      .def_property(
          "parameters", [](const Network& n) { return to_numpy(n.parameters()); },
          [](Network& n, const py::object& values) {
            n.set_parameters(
                to_vector(values, static_cast<long>(n.parameter_count()), "Network.parameters"));
          },
          "Every weight in the documented order (a copy; assign a whole vector to change them)")
      .def_property_readonly("parameter_names", &parameter_names)
      .def("__repr__", [](const Network& n) {
        return "<ncp.Network " + Trainable(n).describe() + ", " + std::to_string(n.inputs()) +
               " inputs, " + std::to_string(n.outputs()) + " outputs>";
      });
  m.def(
      "_make_network",
      [](const Task& task, const std::string& spec, const py::object& env) {
        const auto factory = factory_or_default(env);  // empty: the task's own environment
        const auto sizes = (factory ? factory() : make_environment(task.environment))->sizes();
        return make_network(task, parse_network_spec(spec), sizes);
      },
      py::arg("task"), py::arg("spec"), py::arg("env"));
  m.def(
      "_is_network_file",
      [](const std::filesystem::path& path) {
        std::error_code ec;
        return std::filesystem::is_regular_file(path, ec) && is_network_text(read_text_file(path));
      },
      py::arg("path"));
}

}  // namespace ncp::python
