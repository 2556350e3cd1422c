// ncp.Policy: a circuit driven through a task's mapping, one environment step at a time.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "ncp/engine.hpp"
#include "ncp/task.hpp"
#include "python_environment.hpp"

namespace ncp::python {
namespace {

// The engine at the task's precision, as ncp.evaluate runs it: episodes stepped from Python
// equal evaluate()'s exactly.
RealtimePolicy make_policy(const Task& task, const Circuit& circuit, const py::object& env) {
  auto factory = factory_or_default(env);
  if (!factory) factory = environment_factory(task.environment);
  auto interface = make_interface(task, circuit, factory()->sizes());
  CompiledCircuit compiled(circuit, interface.clamped_neurons(), task.solver);
  return RealtimePolicy(std::move(compiled), std::move(interface), best_isa(), task.warmup_step);
}

// The policy (which does the task's warm-up step itself) and a buffer for the action.
class PolicyHandle {
 public:
  PolicyHandle(const Task& task, const std::optional<Circuit>& circuit, const py::object& env)
      : circuit_(circuit ? *circuit : load_task_circuit(task)),
        policy_(make_policy(task, circuit_, env)),
        action_(static_cast<std::size_t>(policy_.interface().action_size())) {}

  py::array_t<double> step(const py::object& observation) {
    const auto values =
        to_vector(observation, policy_.interface().observation_size(), "Policy.step: observation");
    policy_.step(values, action_);
    return to_numpy(action_);
  }

  RealtimePolicy& policy() { return policy_; }
  const Circuit& circuit() const { return circuit_; }

 private:
  Circuit circuit_;
  RealtimePolicy policy_;
  std::vector<double> action_;
};

}  // namespace

void bind_policy(py::module_& m) {
  py::class_<PolicyHandle>(m, "Policy",
                           "A circuit policy: observation -> sensory neurons -> ODE -> action")
      .def(py::init<const Task&, const std::optional<Circuit>&, const py::object&>(),
           py::arg("task"), py::arg("circuit") = py::none(), py::arg("env") = py::none())
      .def("step", &PolicyHandle::step, py::arg("observation"),
           "One environment step (the task's unfolds of the solver); returns the action")
      .def(
          "reset", [](PolicyHandle& p) { p.policy().reset(); }, "Every neuron back to rest")
      .def_property_readonly(
          "potentials", [](PolicyHandle& p) { return to_numpy(p.policy().potentials()); },
          "Membrane potentials (mV), in the circuit's neuron order")
      .def_property_readonly("circuit", &PolicyHandle::circuit)
      .def_property_readonly("neuron_names",
                             [](const PolicyHandle& p) {
                               std::vector<std::string> names;
                               for (const auto& n : p.circuit().neurons()) names.push_back(n.name);
                               return names;
                             })
      .def_property_readonly(
          "warmup_step", [](PolicyHandle& p) { return p.policy().warmup_step(); },
          "Whether the first step after reset first runs one discarded step (the task's "
          "warm-up; done inside step())")
      .def_property_readonly(
          "observation_size",
          [](PolicyHandle& p) { return p.policy().interface().observation_size(); })
      .def_property_readonly("action_size",
                             [](PolicyHandle& p) { return p.policy().interface().action_size(); });
}

}  // namespace ncp::python
