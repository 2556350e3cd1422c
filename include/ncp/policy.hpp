#pragma once
// A circuit policy: sensory mapping -> solver -> motor mapping, with its own state.
#include <span>
#include <vector>

#include "ncp/interface.hpp"
#include "ncp/solver.hpp"

namespace ncp {

class Policy {
 public:
  Policy(const Circuit& circuit, Interface interface, SolverOptions options);

  void reset();
  // One environment step (model.md): encode, run the unfolds, decode. Allocation-free.
  void step(std::span<const double> observation, std::span<double> action);

  std::span<const double> potentials() const { return potentials_; }
  const Interface& interface() const { return interface_; }
  const Solver& solver() const { return solver_; }

 private:
  Interface interface_;
  Solver solver_;
  std::vector<double> potentials_, scratch_, clamp_values_;
};

}  // namespace ncp
