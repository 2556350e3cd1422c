#pragma once
// The fixed-step hybrid implicit/explicit Euler solver of model.md (supplementary Eq. 2).
#include <span>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/model.hpp"
#include "ncp/solver_options.hpp"

namespace ncp {

// A circuit compiled for simulation. Immutable after construction, so one Solver can serve
// any number of threads; the potentials live with the caller.
class Solver {
 public:
  explicit Solver(const Model& model);
  // `clamped` are the neurons whose potential is forced before every solver step (the
  // sensory neurons of a mapping), in the order of the values given to advance().
  Solver(const Circuit& circuit, std::vector<int> clamped, SolverOptions options = {});

  int size() const { return static_cast<int>(cm_over_dt_.size()); }
  const SolverOptions& options() const { return options_; }
  const std::vector<int>& clamped() const { return clamped_; }

  // Every neuron to -70 mV (held neurons to their value), as the original resets.
  void reset(std::span<double> potentials) const;
  // One environment step: `unfolds` solver steps, each after clamping the inputs.
  // `scratch` must hold size() values; nothing is allocated.
  void advance(std::span<double> potentials, std::span<const double> clamp_values,
               std::span<double> scratch) const;
  // One solver step of dt (no clamping).
  void step(std::span<double> potentials, std::span<double> scratch) const;

 private:
  struct Chemical {
    int source;
    double weight;
    double minus_sigma;
    double reversal;
  };
  struct Gap {
    int other;
    double weight;
  };

  SolverOptions options_;
  std::vector<int> clamped_;
  std::vector<int> held_;  // neurons with a fixed potential
  std::vector<double> held_value_;
  std::vector<char> integrated_;
  std::vector<double> cm_over_dt_, leak_current_, leak_conductance_;
  // Incoming synapses per target neuron, CSR style.
  std::vector<int> chemical_begin_, gap_begin_;
  std::vector<Chemical> chemical_;
  std::vector<Gap> gap_;
};

}  // namespace ncp
