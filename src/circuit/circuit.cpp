#include "ncp/circuit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "ncp/error.hpp"

namespace ncp {

Bounds ParameterBounds::of(ParameterKind kind) const {
  switch (kind) {
    case ParameterKind::weight:
      return weight;
    case ParameterKind::sigma:
      return sigma;
    case ParameterKind::vleak:
      return vleak;
    case ParameterKind::gleak:
      return gleak;
    case ParameterKind::cm:
      return cm;
    case ParameterKind::projection:
      return projection;
  }
  return weight;
}

namespace {

void require_held_potential_in_bounds(double potential, std::string_view neuron) {
  constexpr Bounds b = kHeldPotentialBounds;
  if (!b.contains(potential))
    throw Error(fmt::format("held potential {} of {} is outside [{}, {}]", potential, neuron,
                            b.lower, b.upper));
}

void require_name(std::string_view name) {
  if (auto problem = neuron_name_problem(name); !problem.empty()) throw Error(problem);
}

enum class Sign { any, at_least_zero, positive };

// A value of a neuron or synapse being added: finite, with the sign it needs.
void require_value(double value, Sign sign, std::string_view what, std::string_view where) {
  const bool ok = std::isfinite(value) &&
                  (sign == Sign::any || (sign == Sign::positive ? value > 0 : value >= 0));
  if (!ok)
    throw Error(fmt::format("{} of {} is {}: it must be a finite number{}", what, where, value,
                            sign == Sign::any        ? ""
                            : sign == Sign::positive ? " above 0"
                                                     : " of at least 0"));
}

}  // namespace

bool is_valid_neuron_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxNeuronName) return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    std::string_view("_-.:+()[]/@").find(c) != std::string_view::npos;
    if (!ok) return false;
  }
  return true;
}

std::string neuron_name_problem(std::string_view name) {
  if (is_valid_neuron_name(name)) return {};
  if (name.empty()) return "a neuron needs a name";
  if (name.size() > kMaxNeuronName)
    return fmt::format("neuron name '{}...' is longer than {} characters", name.substr(0, 20),
                       kMaxNeuronName);
  return fmt::format(
      "neuron name '{}' cannot be written to circuit and trace files: use letters, digits "
      "and _ - . : + ( ) [ ] / @ only",
      name);
}

int Circuit::add_neuron(Neuron neuron) {
  require_name(neuron.name);
  require_value(neuron.cm, Sign::positive, "cm", neuron.name);
  require_value(neuron.gleak, Sign::at_least_zero, "gleak", neuron.name);
  require_value(neuron.vleak, Sign::any, "vleak", neuron.name);
  if (neuron.held_potential) require_held_potential_in_bounds(*neuron.held_potential, neuron.name);
  if (index_.contains(neuron.name))
    throw Error(fmt::format("duplicate neuron name '{}'", neuron.name));
  index_.emplace(neuron.name, size());
  neurons_.push_back(std::move(neuron));
  return size() - 1;
}

// Two chemical synapses on the same ordered pair, or two gap junctions on the same unordered
// pair, share a key.
std::uint64_t Circuit::pair_key(const Synapse& synapse) {
  auto a = static_cast<std::uint64_t>(synapse.source);
  auto b = static_cast<std::uint64_t>(synapse.target);
  if (!synapse.is_chemical() && a > b) std::swap(a, b);
  return a << 33 | b << 1 | (synapse.is_chemical() ? 1u : 0u);
}

int Circuit::add_synapse(Synapse synapse) {
  const auto valid = [&](int i) { return i >= 0 && i < size(); };
  if (!valid(synapse.source) || !valid(synapse.target))
    throw Error(fmt::format("synapse {} -> {}: no such neuron (the circuit has {})", synapse.source,
                            synapse.target, size()));
  const auto& target = neurons_[synapse.target];
  const auto& source = neurons_[synapse.source];
  if (target.role == Role::sensory)
    throw Error(fmt::format("synapse {} -> {}: {} is a sensory neuron and cannot receive synapses",
                            source.name, target.name, target.name));
  const bool gap = !synapse.is_chemical();
  const auto where = fmt::format("synapse {} -> {}", source.name, target.name);
  require_value(synapse.weight, Sign::at_least_zero, "weight", where);
  if (!gap) require_value(synapse.sigma, Sign::positive, "sigma", where);
  if (gap && synapse.source == synapse.target)
    throw Error(fmt::format("gap junction from {} to itself", source.name));
  if (!pairs_.insert(pair_key(synapse)).second)
    throw Error(fmt::format("duplicate {} between {} and {}", gap ? "gap junction" : "synapse",
                            source.name, target.name));
  synapses_.push_back(synapse);
  return static_cast<int>(synapses_.size()) - 1;
}

std::optional<int> Circuit::find(std::string_view neuron_name) const {
  const auto it = index_.find(neuron_name);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

int Circuit::find_or_throw(std::string_view neuron_name) const {
  if (auto i = find(neuron_name)) return *i;
  throw Error(fmt::format("unknown neuron '{}'", neuron_name));
}

std::vector<int> Circuit::neurons_with_role(Role role) const {
  std::vector<int> out;
  for (int i = 0; i < size(); ++i)
    if (neurons_[i].role == role) out.push_back(i);
  return out;
}

std::vector<ParameterInfo> Circuit::parameter_layout() const {
  std::vector<ParameterInfo> layout;
  for (int s = 0; s < static_cast<int>(synapses_.size()); ++s) {
    layout.push_back({ParameterKind::weight, bounds_.weight, -1, s});
    if (synapses_[s].is_chemical()) layout.push_back({ParameterKind::sigma, bounds_.sigma, -1, s});
  }
  for (int n = 0; n < size(); ++n) {
    layout.push_back({ParameterKind::vleak, bounds_.vleak, n, -1});
    layout.push_back({ParameterKind::gleak, bounds_.gleak, n, -1});
    layout.push_back({ParameterKind::cm, bounds_.cm, n, -1});
  }
  const std::size_t entries = projection_.input.values.size() + projection_.output.values.size();
  for (std::size_t e = 0; e < entries; ++e)
    layout.push_back({ParameterKind::projection, bounds_.projection, -1, -1, static_cast<int>(e)});
  return layout;
}

std::size_t Circuit::parameter_count() const {
  std::size_t count = 3 * neurons_.size();
  for (const auto& s : synapses_) count += s.is_chemical() ? 2 : 1;
  return count + projection_.input.values.size() + projection_.output.values.size();
}

std::vector<double> Circuit::parameters() const {
  std::vector<double> values;
  values.reserve(parameter_count());
  for (const auto& s : synapses_) {
    values.push_back(s.weight);
    if (s.is_chemical()) values.push_back(s.sigma);
  }
  for (const auto& n : neurons_) {
    values.push_back(n.vleak);
    values.push_back(n.gleak);
    values.push_back(n.cm);
  }
  for (const auto* m : {&projection_.input, &projection_.output})
    values.insert(values.end(), m->values.begin(), m->values.end());
  return values;
}

namespace {

template <class Item>
Item& item_at(std::vector<Item>& items, int index, const char* what) {
  if (index < 0 || index >= static_cast<int>(items.size()))
    throw Error(fmt::format("no {} {} (the circuit has {})", what, index, items.size()));
  return items[static_cast<std::size_t>(index)];
}

void require_finite(double value, const char* what) {
  if (!std::isfinite(value)) throw Error(fmt::format("{}: {} is not a finite number", what, value));
}

}  // namespace

void Circuit::set_neuron_value(int neuron, double Neuron::*field, double value) {
  require_finite(value, "neuron parameter");
  item_at(neurons_, neuron, "neuron").*field = value;
}

void Circuit::set_synapse_value(int synapse, double Synapse::*field, double value) {
  require_finite(value, "synapse parameter");
  item_at(synapses_, synapse, "synapse").*field = value;
}

void Circuit::set_held_potential(int neuron, std::optional<double> potential) {
  Neuron& n = item_at(neurons_, neuron, "neuron");
  if (potential) {
    require_finite(*potential, "held potential");
    require_held_potential_in_bounds(*potential, n.name);
  }
  n.held_potential = potential;
}

void Circuit::rename_neuron(int neuron, std::string new_name) {
  Neuron& n = item_at(neurons_, neuron, "neuron");
  require_name(new_name);
  const auto other = find(new_name);
  if (other && *other != neuron) throw Error(fmt::format("duplicate neuron name '{}'", new_name));
  if (other) return;  // its own name again
  index_.erase(n.name);
  index_.emplace(new_name, neuron);
  n.name = std::move(new_name);
}

void Circuit::set_parameters(std::span<const double> values) {
  if (values.size() != parameter_count())
    throw Error(fmt::format("parameter vector has {} entries, the circuit needs {}", values.size(),
                            parameter_count()));
  std::size_t i = 0;
  for (auto& s : synapses_) {
    s.weight = values[i++];
    if (s.is_chemical()) s.sigma = values[i++];
  }
  for (auto& n : neurons_) {
    n.vleak = values[i++];
    n.gleak = values[i++];
    n.cm = values[i++];
  }
  for (auto* m : {&projection_.input, &projection_.output})
    for (auto& v : m->values) v = values[i++];
}

void Circuit::set_projection(Projection projection) {
  for (const auto& [m, which] :
       {std::pair{&projection.input, "input"}, std::pair{&projection.output, "output"}}) {
    const bool shape_ok = m->rows >= 0 && m->cols >= 0 &&
                          m->values.size() == static_cast<std::size_t>(m->rows) * m->cols &&
                          (m->values.empty() == (m->rows == 0 || m->cols == 0));
    if (!shape_ok)
      throw Error(fmt::format("{} projection: {} entries for a {} x {} matrix", which,
                              m->values.size(), m->rows, m->cols));
    for (const double v : m->values)
      if (!bounds_.projection.contains(v))  // false for NaN too
        throw Error(fmt::format("{} projection: entry {} is outside [{}, {}]", which, v,
                                bounds_.projection.lower, bounds_.projection.upper));
  }
  projection_ = std::move(projection);
}

std::string Circuit::first_out_of_bounds() const {
  const auto layout = parameter_layout();
  const auto values = parameters();
  for (std::size_t i = 0; i < layout.size(); ++i) {
    const auto& p = layout[i];
    if (p.bounds.contains(values[i])) continue;
    const std::string where =
        p.synapse >= 0 ? fmt::format("synapse {} -> {}", neurons_[synapses_[p.synapse].source].name,
                                     neurons_[synapses_[p.synapse].target].name)
        : p.neuron >= 0 ? fmt::format("neuron {}", neurons_[p.neuron].name)
                        : fmt::format("the projection (entry {})", p.entry);
    return fmt::format("{} of {} is {}, outside [{}, {}]", to_string(p.kind), where, values[i],
                       p.bounds.lower, p.bounds.upper);
  }
  return {};
}

namespace {
constexpr std::array<std::string_view, 4> kRoleNames{"sensory", "inter", "command", "motor"};
}

std::string_view to_string(Role role) {
  return kRoleNames[static_cast<int>(role)];
}

std::string_view to_string(SynapseKind kind) {
  switch (kind) {
    case SynapseKind::excitatory:
      return "excitatory";
    case SynapseKind::inhibitory:
      return "inhibitory";
    case SynapseKind::gap_junction:
      return "gap_junction";
  }
  return "";
}

std::string_view to_string(ParameterKind kind) {
  constexpr std::array<std::string_view, kScheduledKinds + 1> names{"w",     "sigma", "vleak",
                                                                    "gleak", "cm",    "projection"};
  return names[static_cast<int>(kind)];
}

std::optional<Role> parse_role(std::string_view text) {
  for (std::size_t i = 0; i < kRoleNames.size(); ++i)
    if (kRoleNames[i] == text) return static_cast<Role>(i);
  return std::nullopt;
}

}  // namespace ncp
