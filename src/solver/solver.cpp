#include "ncp/solver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ncp/error.hpp"

namespace ncp {

Solver::Solver(const Circuit& circuit, std::vector<int> clamped, SolverOptions options)
    : Solver(Model(circuit, std::move(clamped), options)) {}

Solver::Solver(const Model& model) : options_(model.options()), clamped_(model.clamped()) {
  const auto& circuit = model.circuit();
  const int n = model.size();
  held_ = model.held();
  for (int i : held_) held_value_.push_back(*circuit.neurons()[i].held_potential);
  for (int i = 0; i < n; ++i) {
    const auto& neuron = circuit.neurons()[i];
    integrated_.push_back(model.integrated(i) ? 1 : 0);
    cm_over_dt_.push_back(neuron.cm / options_.dt);
    leak_current_.push_back(neuron.gleak * neuron.vleak);
    leak_conductance_.push_back(neuron.gleak);
  }
  // CSR by target neuron, each kind in the Model's order.
  for (int i = 0; i < n; ++i) {
    chemical_begin_.push_back(static_cast<int>(chemical_.size()));
    gap_begin_.push_back(static_cast<int>(gap_.size()));
    for (const auto& in : model.inputs(i)) {
      const auto& s = circuit.synapses()[static_cast<std::size_t>(in.synapse)];
      if (s.is_chemical())
        chemical_.push_back({in.other, s.weight, -s.sigma, s.reversal()});
      else
        gap_.push_back({in.other, s.weight});
    }
  }
  chemical_begin_.push_back(static_cast<int>(chemical_.size()));
  gap_begin_.push_back(static_cast<int>(gap_.size()));
}

void Solver::reset(std::span<double> potentials) const {
  std::fill(potentials.begin(), potentials.end(), kRestPotential);
  for (std::size_t h = 0; h < held_.size(); ++h) potentials[held_[h]] = held_value_[h];
}

void Solver::step(std::span<double> v, std::span<double> next) const {
  const int n = size();
  for (int i = 0; i < n; ++i) {
    if (!integrated_[i]) {
      next[i] = v[i];
      continue;
    }
    double numerator = cm_over_dt_[i] * v[i] + leak_current_[i];
    double denominator = cm_over_dt_[i] + leak_conductance_[i];
    for (int k = chemical_begin_[i]; k < chemical_begin_[i + 1]; ++k) {
      const auto& c = chemical_[k];
      const double g = c.weight / (1.0 + std::exp(c.minus_sigma * (v[c.source] - kSynapseMu)));
      numerator += g * c.reversal;
      denominator += g;
    }
    for (int k = gap_begin_[i]; k < gap_begin_[i + 1]; ++k) {
      numerator += gap_[k].weight * v[gap_[k].other];
      denominator += gap_[k].weight;
    }
    next[i] = numerator / denominator;
  }
  std::copy(next.begin(), next.begin() + n, v.begin());
}

void Solver::advance(std::span<double> v, std::span<const double> clamp_values,
                     std::span<double> scratch) const {
  for (int u = 0; u < options_.unfolds; ++u) {
    for (std::size_t c = 0; c < clamped_.size(); ++c) v[clamped_[c]] = clamp_values[c];
    step(v, scratch);
  }
}

}  // namespace ncp
