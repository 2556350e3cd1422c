#pragma once
// A Python object that C++ code may copy, move and destroy on any thread, with or without
// the GIL: the trainer copies environment factories into its worker threads freely.
#include <pybind11/pybind11.h>

#include <memory>

namespace ncp::python {

class SharedPyObject {
 public:
  SharedPyObject() = default;
  // Needs the GIL (like any use of a py::object).
  explicit SharedPyObject(pybind11::object object)
      : holder_(new pybind11::object(std::move(object)), &release) {}

  // The object itself; use it only while holding the GIL.
  const pybind11::object& get() const { return *holder_; }
  explicit operator bool() const { return holder_ != nullptr; }

 private:
  // The last owner drops the reference, taking the GIL for it.
  static void release(pybind11::object* object) {
    pybind11::gil_scoped_acquire gil;
    delete object;
  }
  std::shared_ptr<pybind11::object> holder_;
};

}  // namespace ncp::python
