// ncp.evaluate_population: objective estimates of a (P, D) array of parameter vectors, on the
// C++ engine over every thread with the GIL released (ncp/population.hpp).
#include <fmt/format.h>

#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "ncp/error.hpp"
#include "ncp/population.hpp"

namespace ncp::python {
namespace {

constexpr const char* kWho = "evaluate_population";

std::string shape_text(const py::array& array) {
  std::string shape;
  for (py::ssize_t d = 0; d < array.ndim(); ++d)
    shape += fmt::format("{}{}", d ? ", " : "", array.shape(d));
  return array.ndim() == 1 ? shape + "," : shape;
}

// `thetas` as rows of the circuit's parameter vector, refused with its shape unless it is a
// (P, D) array of numbers.
ParameterTable parameter_table(const py::object& thetas, std::size_t columns) {
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(thetas);
  if (!array)
    throw Error(fmt::format("{}: thetas: expected a 2-D array of numbers, got {}", kWho,
                            py::str(py::type::of(thetas)).cast<std::string>()));
  if (array.ndim() != 2 || static_cast<std::size_t>(array.shape(1)) != columns)
    throw Error(
        fmt::format("{}: thetas has shape ({}), expected (P, {}): one row per candidate, "
                    "one column per parameter of the circuit{}",
                    kWho, shape_text(array), columns,
                    array.ndim() == 1 ? " (a single vector v: v[None, :])" : ""));
  ParameterTable table;
  table.rows = static_cast<std::size_t>(array.shape(0));
  table.columns = columns;
  table.values.assign(array.data(), array.data() + array.size());
  return table;
}

py::array_t<double> evaluate_population_binding(const Task& task,
                                                const std::optional<Circuit>& circuit,
                                                const py::object& thetas, int episodes,
                                                std::uint64_t seed, bool common_seeds,
                                                int threads) {
  const auto limit = limit_threads(threads, kWho);
  const Circuit base = population_circuit(task, circuit ? *circuit : load_task_circuit(task));
  const auto table = parameter_table(thetas, base.parameter_count());
  check_population(table, base, fmt::format("{}: thetas", kWho));
  PopulationOptions options;
  options.episodes = episodes;
  options.seed = seed;
  options.common_seeds = common_seeds;
  std::vector<double> objectives;
  {
    py::gil_scoped_release release;
    objectives = evaluate_population(task, base, table, options);
  }
  return to_numpy(objectives);
}

}  // namespace

void bind_population(py::module_& m) {
  m.def("_evaluate_population", &evaluate_population_binding, py::arg("task"), py::arg("circuit"),
        py::arg("thetas"), py::arg("episodes"), py::arg("seed"), py::arg("common_seeds"),
        py::arg("threads"));
  m.def(
      "_population_circuit",
      [](const Task& task, const std::optional<Circuit>& circuit) {
        return population_circuit(task, circuit ? *circuit : load_task_circuit(task));
      },
      py::arg("task"), py::arg("circuit"));
  m.def(
      "population_seed",
      [](std::uint64_t seed, std::size_t index) { return population_seed(seed, index); },
      py::arg("seed"), py::arg("index"),
      "The seed of candidate `index`'s episodes in evaluate_population(seed=seed): "
      "ncp.evaluate(task, circuit, seed=population_seed(seed, index)) runs the same episodes");
}

}  // namespace ncp::python
