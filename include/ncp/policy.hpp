#pragma once
// A circuit policy: sensory mapping -> solver -> motor mapping, with its own state.
#include <span>
#include <vector>

#include "ncp/interface.hpp"
#include "ncp/solver.hpp"

namespace ncp {

// With `warmup_step` (a task's `model.warmup_step`, the original's choice) the first step()
// after reset() first runs one discarded step on the same observation, so every caller gets
// the episodes the evaluator runs without repeating that rule.
class Policy {
 public:
  Policy(const Circuit& circuit, Interface interface, SolverOptions options,
         bool warmup_step = false);

  void reset();
  // One environment step (model.md): encode, run the unfolds, decode. Allocation-free.
  void step(std::span<const double> observation, std::span<double> action);
  bool warmup_step() const { return warmup_step_; }

  std::span<const double> potentials() const { return potentials_; }
  const Interface& interface() const { return interface_; }
  const Solver& solver() const { return solver_; }

 private:
  Interface interface_;
  Solver solver_;
  std::vector<double> potentials_, scratch_, clamp_values_;
  bool warmup_step_;
  bool warmup_pending_ = false;
};

}  // namespace ncp
