#include "ncp/solver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ncp/error.hpp"

namespace ncp {

Solver::Solver(const Circuit& circuit, std::vector<int> clamped, SolverOptions options)
    : options_(options), clamped_(std::move(clamped)) {
  if (!(options_.dt > 0) || !std::isfinite(options_.dt))
    throw Error(fmt::format("solver time step must be positive, got {}", options_.dt));
  if (options_.unfolds < 1 || options_.unfolds > kMaxUnfolds)
    throw Error(
        fmt::format("solver unfolds must be in 1..{}, got {}", kMaxUnfolds, options_.unfolds));
  const int n = circuit.size();
  integrated_.assign(n, 1);
  for (int i : clamped_) {
    if (i < 0 || i >= n) throw Error(fmt::format("clamped neuron {} is not in the circuit", i));
    integrated_[i] = 0;
  }
  for (int i = 0; i < n; ++i) {
    const auto& neuron = circuit.neurons()[i];
    cm_over_dt_.push_back(neuron.cm / options_.dt);
    leak_current_.push_back(neuron.gleak * neuron.vleak);
    leak_conductance_.push_back(neuron.gleak);
    if (neuron.held_potential && integrated_[i]) {
      held_.push_back(i);
      held_value_.push_back(*neuron.held_potential);
      integrated_[i] = 0;
    }
  }
  // Bucket the synapses by the neuron whose update they enter.
  std::vector<std::vector<Chemical>> chemical(n);
  std::vector<std::vector<Gap>> gap(n);
  for (const auto& s : circuit.synapses()) {
    if (s.is_chemical()) {
      chemical[s.target].push_back({s.source, s.weight, -s.sigma, s.reversal()});
    } else {
      gap[s.target].push_back({s.source, s.weight});
      if (options_.gap_junctions == GapJunctionMode::bidirectional)
        gap[s.source].push_back({s.target, s.weight});
    }
  }
  for (int i = 0; i < n; ++i) {
    chemical_begin_.push_back(static_cast<int>(chemical_.size()));
    chemical_.insert(chemical_.end(), chemical[i].begin(), chemical[i].end());
    gap_begin_.push_back(static_cast<int>(gap_.size()));
    gap_.insert(gap_.end(), gap[i].begin(), gap[i].end());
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
