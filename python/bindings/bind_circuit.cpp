// ncp.Circuit: load, save, build in code, and every parameter as numpy arrays.
#include <fmt/format.h>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <optional>
#include <variant>

#include "bindings.hpp"
#include "ncp/circuit.hpp"
#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/generate.hpp"

namespace ncp::python {
namespace {

using NeuronRef = std::variant<int, std::string>;  // an index or a name

int resolve(const Circuit& c, const NeuronRef& ref) {
  if (const auto* name = std::get_if<std::string>(&ref)) return c.find_or_throw(*name);
  const int index = std::get<int>(ref);
  if (index < 0 || index >= c.size())
    throw Error(fmt::format("neuron index {} out of range (the circuit has {})", index, c.size()));
  return index;
}

Role role_from(const std::string& text) {
  if (auto role = parse_role(text)) return *role;
  throw Error(fmt::format("unknown neuron role '{}' (sensory, inter, command, motor)", text));
}

SynapseKind chemical_kind_from(const std::string& text) {
  if (text == "excitatory") return SynapseKind::excitatory;
  if (text == "inhibitory") return SynapseKind::inhibitory;
  throw Error(
      fmt::format("unknown synapse kind '{}' (excitatory, inhibitory; gap junctions "
                  "have add_gap_junction)",
                  text));
}

// One per-neuron or per-synapse parameter as a numpy array, read and written as a whole.
template <class Item, class Field>
void def_array(py::class_<Circuit>& c, const char* name, Field field, const char* doc) {
  constexpr bool per_synapse = std::is_same_v<Item, Synapse>;
  const auto items = [](Circuit & circuit) -> auto& {
    if constexpr (per_synapse)
      return circuit.synapses();
    else
      return circuit.neurons();
  };
  c.def_property(
      name,
      [items, field](Circuit& circuit) {
        std::vector<double> values;
        for (const auto& item : items(circuit)) values.push_back(item.*field);
        return to_numpy(values);
      },
      [items, field, name](Circuit& circuit, const py::object& value) {
        const auto count = static_cast<long>(items(circuit).size());
        const auto values = to_vector(value, count, fmt::format("Circuit.{}", name));
        for (int i = 0; i < count; ++i) {
          if constexpr (per_synapse)
            circuit.set_synapse_value(i, field, values[i]);
          else
            circuit.set_neuron_value(i, field, values[i]);
        }
      },
      doc);
}

void bind_parts(py::module_& m) {
  py::class_<Neuron>(m, "Neuron", "A copy of one neuron of a circuit (read-only)")
      .def_readonly("name", &Neuron::name)
      .def_property_readonly("role", [](const Neuron& n) { return std::string(to_string(n.role)); })
      .def_readonly("cm", &Neuron::cm)
      .def_readonly("gleak", &Neuron::gleak)
      .def_readonly("vleak", &Neuron::vleak)
      .def_readonly("held_potential", &Neuron::held_potential)
      .def("__repr__", [](const Neuron& n) {
        return fmt::format("Neuron('{}', role='{}', cm={}, gleak={}, vleak={})", n.name,
                           to_string(n.role), n.cm, n.gleak, n.vleak);
      });
  py::class_<Synapse>(m, "Synapse", "A copy of one synapse or gap junction (read-only)")
      .def_readonly("source", &Synapse::source)
      .def_readonly("target", &Synapse::target)
      .def_property_readonly("kind",
                             [](const Synapse& s) { return std::string(to_string(s.kind)); })
      .def_readonly("weight", &Synapse::weight)
      .def_readonly("sigma", &Synapse::sigma)
      .def("__repr__", [](const Synapse& s) {
        return fmt::format("Synapse({} -> {}, kind='{}', weight={}, sigma={})", s.source, s.target,
                           to_string(s.kind), s.weight, s.sigma);
      });
}

void bind_files(py::class_<Circuit>& c) {
  c.def_static("load", &load_circuit, py::arg("path_or_name"),
               "A .ncp or original .bnn file, or a built-in circuit ('tw', 'parking', ...)")
      .def_static(
          "tw", [] { return load_circuit("tw"); }, "The untrained tap-withdrawal circuit")
      .def_static("from_ncp", &parse_ncp, py::arg("text"), py::arg("source") = "<string>")
      .def_static("from_bnn", &parse_bnn, py::arg("text"), py::arg("source") = "<string>")
      .def(
          "save",
          [](const Circuit& self, const std::filesystem::path& path) { save_circuit(self, path); },
          py::arg("path"), "Writes .ncp (or .bnn by the file extension), atomically")
      .def("to_ncp", &format_ncp)
      .def("to_bnn", &format_bnn);
}

void bind_wiring(py::class_<Circuit>& c) {
  c.def(
       "add_neuron",
       [](Circuit& self, std::string name, const std::string& role, double cm, double gleak,
          double vleak, std::optional<double> held) {
         return self.add_neuron({std::move(name), role_from(role), cm, gleak, vleak, held});
       },
       py::arg("name"), py::arg("role") = "inter", py::arg("cm") = 0.05, py::arg("gleak") = 1.0,
       py::arg("vleak") = -70.0, py::arg("held_potential") = py::none(),
       "Adds a neuron; returns its index")
      .def(
          "add_synapse",
          [](Circuit& self, const NeuronRef& source, const NeuronRef& target,
             const std::string& kind, double weight, double sigma) {
            return self.add_synapse({resolve(self, source), resolve(self, target),
                                     chemical_kind_from(kind), weight, sigma});
          },
          py::arg("source"), py::arg("target"), py::arg("kind") = "excitatory",
          py::arg("weight") = 1.0, py::arg("sigma") = 0.1,
          "Adds a chemical synapse (neurons by index or name); returns its index")
      .def(
          "add_gap_junction",
          [](Circuit& self, const NeuronRef& a, const NeuronRef& b, double weight) {
            return self.add_synapse(
                {resolve(self, a), resolve(self, b), SynapseKind::gap_junction, weight, 0.1});
          },
          py::arg("a"), py::arg("b"), py::arg("weight") = 1.0,
          "Adds a gap junction (electrical synapse); returns its synapse index")
      .def_property_readonly("neurons", &Circuit::neurons)
      .def_property_readonly("synapses", &Circuit::synapses)
      .def_property_readonly("neuron_names",
                             [](const Circuit& self) {
                               std::vector<std::string> names;
                               for (const auto& n : self.neurons()) names.push_back(n.name);
                               return names;
                             })
      .def("find", &Circuit::find, py::arg("name"), "The index of a neuron, or None")
      .def(
          "neurons_with_role",
          [](const Circuit& self, const std::string& role) {
            return self.neurons_with_role(role_from(role));
          },
          py::arg("role"))
      .def("__len__", &Circuit::size);
}

void bind_parameters(py::class_<Circuit>& c) {
  c.def_property(
       "parameters", [](const Circuit& self) { return to_numpy(self.parameters()); },
       [](Circuit& self, const py::object& value) {
         self.set_parameters(
             to_vector(value, static_cast<long>(self.parameter_count()), "Circuit.parameters"));
       },
       "The flat parameter vector the trainer searches (see parameter_kinds)")
      .def_property_readonly("parameter_kinds",
                             [](const Circuit& self) {
                               std::vector<std::string> kinds;
                               for (const auto& p : self.parameter_layout())
                                 kinds.emplace_back(to_string(p.kind));
                               return kinds;
                             })
      .def_property_readonly(
          "parameter_bounds",
          [](const Circuit& self) {
            std::vector<double> lower, upper;
            for (const auto& p : self.parameter_layout()) {
              lower.push_back(p.bounds.lower);
              upper.push_back(p.bounds.upper);
            }
            return py::make_tuple(to_numpy(lower), to_numpy(upper));
          },
          "(lower, upper) arrays beside `parameters`")
      .def(
          "first_out_of_bounds",
          [](const Circuit& self) -> std::optional<std::string> {
            auto what = self.first_out_of_bounds();
            if (what.empty()) return std::nullopt;
            return what;
          },
          "The first parameter outside its bounds, described, or None");
  def_array<Synapse>(c, "weight", &Synapse::weight, "Per synapse: w (or gap conductance)");
  def_array<Synapse>(c, "sigma", &Synapse::sigma, "Per synapse: sigma (unused by gap junctions)");
  def_array<Neuron>(c, "cm", &Neuron::cm, "Per neuron: membrane capacitance");
  def_array<Neuron>(c, "gleak", &Neuron::gleak, "Per neuron: leak conductance");
  def_array<Neuron>(c, "vleak", &Neuron::vleak, "Per neuron: leak potential (mV)");
}

py::object matrix_to_numpy(const Matrix& m) {
  if (m.empty()) return py::none();
  py::array_t<double> out({m.rows, m.cols});
  std::copy(m.values.begin(), m.values.end(), out.mutable_data());
  return out;
}

Matrix matrix_from(const py::object& value, const char* what) {
  if (value.is_none()) return {};
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!array || array.ndim() != 2 || array.shape(0) < 1 || array.shape(1) < 1)
    throw Error(fmt::format("Circuit.{}: expected a 2-D array (or None)", what));
  Matrix m{static_cast<int>(array.shape(0)), static_cast<int>(array.shape(1)), {}};
  m.values.assign(array.data(), array.data() + array.size());
  return m;
}

// The learned projections as 2-D arrays (None when absent), read and set as a whole.
void bind_projection(py::class_<Circuit>& c) {
  c.def_property(
       "input_projection",
       [](const Circuit& self) { return matrix_to_numpy(self.projection().input); },
       [](Circuit& self, const py::object& value) {
         Projection p = self.projection();
         p.input = matrix_from(value, "input_projection");
         self.set_projection(std::move(p));
       },
       "observation x projected inputs, or None")
      .def_property(
          "output_projection",
          [](const Circuit& self) { return matrix_to_numpy(self.projection().output); },
          [](Circuit& self, const py::object& value) {
            Projection p = self.projection();
            p.output = matrix_from(value, "output_projection");
            self.set_projection(std::move(p));
          },
          "projected outputs x actions, or None");
}

NeuronNaming naming(bool generic_names) {
  return generic_names ? NeuronNaming::generic : NeuronNaming::tw_when_tw_sized;
}

// The wiring generators (docs/wiring.md), as `ncp circuit generate` takes them.
void bind_generators(py::module_& m) {
  m.def(
      "generate_ncp",
      [](int sensory, int inter, int command, int motor, int sensory_fanout, int inter_fanout,
         int recurrent, int motor_fanin, std::uint64_t seed, bool generic_names) {
        NcpWiringOptions o;
        o.sizes = {sensory, inter, command, motor};
        o.sensory_fanout = sensory_fanout;
        o.inter_fanout = inter_fanout;
        o.recurrent_command_synapses = recurrent;
        o.motor_fanin = motor_fanin;
        o.naming = naming(generic_names);
        return generate_ncp_wiring(o, seed);
      },
      py::arg("sensory") = 4, py::arg("inter") = 3, py::arg("command") = 2, py::arg("motor") = 2,
      py::arg("sensory_fanout") = 2, py::arg("inter_fanout") = 2, py::arg("recurrent") = 2,
      py::arg("motor_fanin") = 2, py::arg("seed") = 1, py::arg("generic_names") = false,
      "A layered neural circuit policy (ncps' NCP wiring)");
  m.def(
      "generate_auto_ncp",
      [](int units, int motor, int sensory, double sparsity, std::uint64_t seed,
         bool generic_names) {
        AutoNcpOptions o;
        o.units = units;
        o.motor = motor;
        o.sensory = sensory;
        o.sparsity = sparsity;
        o.naming = naming(generic_names);
        return generate_auto_ncp(o, seed);
      },
      py::arg("units") = 7, py::arg("motor") = 2, py::arg("sensory") = 4, py::arg("sparsity") = 0.5,
      py::arg("seed") = 1, py::arg("generic_names") = false,
      "An NCP sized by ncps' AutoNCP from its units and motor neurons");
  m.def(
      "generate_random_circuit",
      [](int sensory, int inter, int command, int motor, int synapses, std::uint64_t seed,
         bool generic_names) {
        RandomCircuitOptions o;
        o.sizes = {sensory, inter, command, motor};
        o.synapses = synapses;
        o.naming = naming(generic_names);
        return generate_random_circuit(o, seed);
      },
      py::arg("sensory") = 4, py::arg("inter") = 3, py::arg("command") = 2, py::arg("motor") = 2,
      py::arg("synapses") = 28, py::arg("seed") = 1, py::arg("generic_names") = false,
      "The original release's random circuit (TW's size by default)");
  m.def(
      "generate_full_circuit",
      [](int sensory, int inter, int command, int motor, bool self_connections, std::uint64_t seed,
         bool generic_names) {
        FullCircuitOptions o;
        o.sizes = {sensory, inter, command, motor};
        o.self_connections = self_connections;
        o.naming = naming(generic_names);
        return generate_full_circuit(o, seed);
      },
      py::arg("sensory") = 4, py::arg("inter") = 3, py::arg("command") = 2, py::arg("motor") = 2,
      py::arg("self_connections") = false, py::arg("seed") = 1, py::arg("generic_names") = false,
      "Every non-sensory neuron with a synapse from every other neuron");
}

}  // namespace

void bind_circuit(py::module_& m) {
  bind_parts(m);
  py::class_<Circuit> c(m, "Circuit", "A neuronal circuit: neurons, synapses, gap junctions");
  c.def(py::init<>())
      .def_readwrite("name", &Circuit::name)
      .def("copy", [](const Circuit& self) { return Circuit(self); })
      .def("__copy__", [](const Circuit& self) { return Circuit(self); })
      .def("__deepcopy__", [](const Circuit& self, const py::dict&) { return Circuit(self); })
      .def("__eq__",
           [](const Circuit& a, const Circuit& b) { return format_ncp(a) == format_ncp(b); })
      .def("__repr__", [](const Circuit& self) {
        return fmt::format("<ncp.Circuit '{}': {} neurons, {} synapses, {} parameters>", self.name,
                           self.size(), self.synapses().size(), self.parameter_count());
      });
  bind_files(c);
  bind_wiring(c);
  bind_parameters(c);
  bind_projection(c);
  bind_generators(m);
}

}  // namespace ncp::python
