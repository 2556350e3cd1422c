#include "ncp/model.hpp"

#include <fmt/format.h>

#include <cmath>

#include "ncp/error.hpp"

namespace ncp {
namespace {

void validate(const SolverOptions& o) {
  if (!(o.dt > 0) || !std::isfinite(o.dt))
    throw Error(fmt::format("solver time step must be positive, got {}", o.dt));
  if (o.unfolds < 1 || o.unfolds > kMaxUnfolds)
    throw Error(fmt::format("solver unfolds must be in 1..{}, got {}", kMaxUnfolds, o.unfolds));
}

}  // namespace

Model::Model(Circuit circuit, std::vector<int> clamped, SolverOptions options)
    : circuit_(std::move(circuit)), options_(options), clamped_(std::move(clamped)) {
  validate(options_);
  const int n = circuit_.size();
  update_.assign(static_cast<std::size_t>(n), NeuronUpdate::integrated);
  for (int i : clamped_) {
    if (i < 0 || i >= n) throw Error(fmt::format("clamped neuron {} is not in the circuit", i));
    update_[static_cast<std::size_t>(i)] = NeuronUpdate::clamped;
  }
  for (int i = 0; i < n; ++i) {
    auto& update = update_[static_cast<std::size_t>(i)];
    if (update == NeuronUpdate::integrated && circuit_.neurons()[i].held_potential)
      update = NeuronUpdate::held;
    if (update == NeuronUpdate::held) held_.push_back(i);
    if (update == NeuronUpdate::integrated) integrated_.push_back(i);
  }
  std::vector<std::vector<SynapseInput>> inputs(static_cast<std::size_t>(n));
  const auto& synapses = circuit_.synapses();
  for (std::size_t k = 0; k < synapses.size(); ++k) {
    const auto& s = synapses[k];
    const int index = static_cast<int>(k);
    inputs[static_cast<std::size_t>(s.target)].push_back({index, s.source});
    if (!s.is_chemical() && options_.gap_junctions == GapJunctionMode::bidirectional)
      inputs[static_cast<std::size_t>(s.source)].push_back({index, s.target});
  }
  input_begin_.reserve(static_cast<std::size_t>(n) + 1);
  for (const auto& list : inputs) {
    input_begin_.push_back(static_cast<int>(input_.size()));
    input_.insert(input_.end(), list.begin(), list.end());
  }
  input_begin_.push_back(static_cast<int>(input_.size()));
}

std::span<const SynapseInput> Model::inputs(int neuron) const {
  const auto i = static_cast<std::size_t>(neuron);
  return std::span(input_).subspan(static_cast<std::size_t>(input_begin_[i]),
                                   static_cast<std::size_t>(input_begin_[i + 1] - input_begin_[i]));
}

}  // namespace ncp
