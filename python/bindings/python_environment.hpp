#pragma once
// Environments written in Python (any object with Gymnasium-style reset(seed=) and
// step(action)) as ncp::Environment, so the C++ evaluator and trainer can run them.
#include <atomic>

#include "bindings.hpp"
#include "ncp/environment.hpp"

namespace ncp::python {

// Makes a new Python environment per call by calling `factory` (a class or a function with
// no arguments), taking the GIL for every call into Python. When a Python call raises, the
// exception propagates and `stop` (if given) is set so that parallel work ends soon.
// Needs the GIL; validates one instance now.
EnvironmentFactory python_environment_factory(const py::object& factory,
                                              std::atomic<bool>* stop = nullptr);

// The factory to use for `env`: the task's named environment when `env` is None.
EnvironmentFactory factory_or_default(const py::object& env, std::atomic<bool>* stop = nullptr);

}  // namespace ncp::python
