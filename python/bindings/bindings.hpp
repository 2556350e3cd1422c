#pragma once
// The pieces of the `ncp._ncp` extension, one per area of the library (docs/python.md).
#include <tbb/global_control.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "ncp/trainable.hpp"

namespace ncp::python {

namespace py = pybind11;

void bind_circuit(py::module_& m);
void bind_network(py::module_& m);
void bind_environment(py::module_& m);
void bind_task(py::module_& m);
void bind_policy(py::module_& m);
void bind_evaluate(py::module_& m);
void bind_population(py::module_& m);
void bind_train(py::module_& m);

// What ncp.evaluate, ncp.trace and ncp.train take as the policy: a Circuit, a Network, or None
// (the task's circuit).
using PolicyArgument = std::optional<std::variant<Circuit, Network>>;
Trainable policy_or_task_circuit(const Task& task, const PolicyArgument& policy);

// A new float64 numpy array holding a copy of `values`.
py::array_t<double> to_numpy(std::span<const double> values);
// `object` (a number, sequence or array) as doubles; throws ncp::Error naming `what` unless
// it is a number or a flat (1-D) sequence or array with exactly `expected` entries (any count when
// expected < 0) and none is NaN or, unless `allow_infinite`, infinite.
std::vector<double> to_vector(const py::handle& object, long expected, const std::string& what,
                              bool allow_infinite = false);
// At most `threads` worker threads while the result lives (none for 0: every core); throws
// ncp::Error naming `who` for a negative count.
std::unique_ptr<tbb::global_control> limit_threads(int threads, const std::string& who);

}  // namespace ncp::python
