// The `ncp._ncp` extension module. The package `ncp` (python/ncp/__init__.py) re-exports it
// with a few pure-Python helpers.
#include <fmt/format.h>

#include <cmath>

#include "bindings.hpp"
#include "ncp/error.hpp"

namespace ncp::python {

py::array_t<double> to_numpy(std::span<const double> values) {
  py::array_t<double> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

std::vector<double> to_vector(const py::handle& object, long expected, const std::string& what,
                              bool allow_infinite) {
  // ensure() converts what numpy can and returns a null array (error cleared) otherwise.
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(object);
  if (!array)
    throw Error(fmt::format("{}: expected numbers, got {}", what,
                            py::str(py::type::of(object)).cast<std::string>()));
  // A (2, 1) or (1, 2, 1) array is not a vector of 2 (it used to be flattened silently).
  if (array.ndim() > 1) {
    std::string shape;
    for (py::ssize_t d = 0; d < array.ndim(); ++d)
      shape += fmt::format("{}{}", d ? ", " : "", array.shape(d));
    throw Error(fmt::format("{}: expected a flat vector of numbers, got an array of shape ({})",
                            what, shape));
  }
  const auto size = static_cast<long>(array.size());
  if (expected >= 0 && size != expected)
    throw Error(fmt::format("{}: expected {} values, got {}", what, expected, size));
  std::vector<double> values(array.data(), array.data() + size);
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::isnan(values[i]) || (!allow_infinite && std::isinf(values[i])))
      throw Error(fmt::format("{}: entry {} is {}, not a finite number", what, i, values[i]));
  return values;
}

std::unique_ptr<tbb::global_control> limit_threads(int threads, const std::string& who) {
  if (threads < 0) throw Error(fmt::format("{}: threads must be at least 0 (0: all cores)", who));
  if (threads == 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               static_cast<std::size_t>(threads));
}

}  // namespace ncp::python

PYBIND11_MODULE(_ncp, m) {
  namespace py = pybind11;
  using namespace ncp::python;
  m.doc() = "Neuronal circuit policies: circuits, environments, tasks, evaluation and training";
  // Every error ncp reports (bad file, unknown name, out-of-range option) arrives as
  // ncp.Error, a ValueError carrying the C++ message.
  py::register_exception<ncp::Error>(m, "Error", PyExc_ValueError);
  bind_circuit(m);
  bind_network(m);
  bind_environment(m);
  bind_task(m);
  bind_policy(m);
  bind_evaluate(m);
  bind_population(m);
  bind_train(m);
}
