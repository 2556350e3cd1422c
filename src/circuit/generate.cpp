#include "ncp/generate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <unordered_set>
#include <utility>
#include <vector>

#include "circuit/tw_neurons.hpp"
#include "ncp/error.hpp"
#include "ncp/random.hpp"

namespace ncp {
namespace {

// circuits/tw.ncp's neurons in its order, which is the original .bnn files' index order: the
// original random circuits' valid targets [2, 3, 4, 5, 8, 9, 10] are exactly its non-sensory
// neurons.
using detail::kTwNeurons;
constexpr RoleSizes kTwSizes{4, 3, 2, 2};

void require(bool ok, const std::string& message) {
  if (!ok) throw Error(message);
}

void require_count(long long value, long long low, long long high, std::string_view what) {
  require(value >= low && value <= high,
          fmt::format("{} must be from {} to {}, got {}", what, low, high, value));
}

void check_sizes(const RoleSizes& s, int least_inner) {
  require_count(s.sensory, 1, kMaxGeneratedNeurons, "the number of sensory neurons");
  require_count(s.inter, least_inner, kMaxGeneratedNeurons, "the number of inter neurons");
  require_count(s.command, least_inner, kMaxGeneratedNeurons, "the number of command neurons");
  require_count(s.motor, 1, kMaxGeneratedNeurons, "the number of motor neurons");
  require_count(static_cast<long long>(s.sensory) + s.inter + s.command + s.motor, 1,
                kMaxGeneratedNeurons, "the number of neurons");
}

void check_initial(const InitialValues& v) {
  const ParameterBounds b;
  const auto in = [](Bounds bounds, double value, std::string_view what) {
    require(bounds.contains(value), fmt::format("initial {} {} is outside [{}, {}]", what, value,
                                                bounds.lower, bounds.upper));
  };
  in(b.cm, v.cm, "cm");
  in(b.gleak, v.gleak, "gleak");
  in(b.vleak, v.vleak, "vleak");
  in(b.sigma, v.sigma, "sigma");
  in(b.weight, v.weight.lower, "lowest weight");
  in(b.weight, v.weight.upper, "highest weight");
  require(v.weight.lower <= v.weight.upper, "the initial weight range is empty");
}

void check_synapse_count(long long count) {
  require(count <= kMaxGeneratedSynapses,
          fmt::format("the circuit would have up to {} synapses; at most {} are generated", count,
                      kMaxGeneratedSynapses));
}

// `k` distinct values of [0, n) (Floyd's algorithm): as a set uniform, as random sampling
// without replacement, and without building a pool of n values.
std::vector<std::int64_t> sample_distinct(std::int64_t n, std::int64_t k, Random& rng) {
  std::vector<std::int64_t> out;
  std::unordered_set<std::int64_t> taken;
  for (std::int64_t j = n - k; j < n; ++j) {
    auto t = static_cast<std::int64_t>(rng.below(static_cast<std::uint64_t>(j + 1)));
    if (!taken.insert(t).second) {
      t = j;
      taken.insert(t);
    }
    out.push_back(t);
  }
  return out;
}

std::string neuron_name(Role role, int index) {
  const char letter = role == Role::sensory   ? 'S'
                      : role == Role::inter   ? 'I'
                      : role == Role::command ? 'C'
                                              : 'M';
  return fmt::format("{}{}", letter, index);
}

// A circuit of neurons only, named as `naming` says.
Circuit make_neurons(const RoleSizes& sizes, NeuronNaming naming, const InitialValues& v,
                     std::string name) {
  Circuit circuit;
  circuit.name = std::move(name);
  const auto add = [&](std::string neuron, Role role) {
    circuit.add_neuron({std::move(neuron), role, v.cm, v.gleak, v.vleak, std::nullopt});
  };
  if (naming == NeuronNaming::tw_when_tw_sized && sizes == kTwSizes) {
    for (const auto& [neuron, role] : kTwNeurons) add(std::string(neuron), role);
    return circuit;
  }
  const std::array<std::pair<Role, int>, 4> layers{{{Role::sensory, sizes.sensory},
                                                    {Role::inter, sizes.inter},
                                                    {Role::command, sizes.command},
                                                    {Role::motor, sizes.motor}}};
  for (const auto& [role, count] : layers)
    for (int i = 0; i < count; ++i) add(neuron_name(role, i), role);
  return circuit;
}

// U(range), to 4 decimals as the original release wrote its random circuits: files stay
// readable and every value reads back exactly.
double draw_weight(Bounds range, Random& rng) {
  const double w = std::round(rng.uniform(range.lower, range.upper) * 1e4) / 1e4;
  return std::clamp(w, range.lower, range.upper);
}

// Adds chemical synapses with ncps' polarity odds and the initial weight range.
class SynapseMaker {
 public:
  SynapseMaker(Circuit& circuit, const InitialValues& v, Random& rng, double excitatory_odds)
      : circuit_(circuit), v_(v), rng_(rng), excitatory_odds_(excitatory_odds) {}
  void operator()(int source, int target) {
    const bool excitatory = rng_.uniform() < excitatory_odds_;
    const double weight = draw_weight(v_.weight, rng_);
    circuit_.add_synapse({source, target,
                          excitatory ? SynapseKind::excitatory : SynapseKind::inhibitory, weight,
                          v_.sigma});
  }

 private:
  Circuit& circuit_;
  const InitialValues& v_;
  Random& rng_;
  double excitatory_odds_;
};

// One key per pair as Circuit counts duplicates: ordered for chemical synapses, unordered for
// gap junctions.
std::uint64_t pair_key(int source, int target, bool gap) {
  auto a = static_cast<std::uint64_t>(source);
  auto b = static_cast<std::uint64_t>(target);
  if (gap && a > b) std::swap(a, b);
  return a << 33 | b << 1 | (gap ? 0u : 1u);
}

int size_of(const std::vector<int>& v) {
  return static_cast<int>(v.size());
}

// ncps' rule between two layers: each `picker` links to `count` distinct `picked` neurons;
// each picked neuron no picker reached is linked to clip(int(pickers * count / picked), 1,
// pickers) distinct pickers, so that it is not cut off. `link(picker, picked)` adds the
// synapse in the layer's direction (a fan-in picks its sources).
template <class Link>
void connect_layers(const std::vector<int>& pickers, const std::vector<int>& picked, int count,
                    Random& rng, Link link) {
  std::vector<bool> reached(picked.size(), false);
  for (const int p : pickers) {
    for (const auto j : sample_distinct(size_of(picked), count, rng)) {
      reached[static_cast<std::size_t>(j)] = true;
      link(p, picked[static_cast<std::size_t>(j)]);
    }
  }
  const auto mean = static_cast<long long>(pickers.size()) * count / size_of(picked);
  const auto fill = std::clamp<long long>(mean, 1, size_of(pickers));
  for (std::size_t j = 0; j < picked.size(); ++j) {
    if (reached[j]) continue;
    for (const auto i : sample_distinct(size_of(pickers), fill, rng))
      link(pickers[static_cast<std::size_t>(i)], picked[j]);
  }
}

void check_fanout(int value, int layer, std::string_view what, std::string_view layer_name) {
  require(value >= 1, fmt::format("the {} must be at least 1, got {}", what, value));
  require(value <= layer, fmt::format("the {} {} is larger than the {} {} neurons it picks from",
                                      what, value, layer, layer_name));
}

void check_ncp(const NcpWiringOptions& o) {
  check_sizes(o.sizes, 1);
  check_initial(o.initial);
  const RoleSizes& s = o.sizes;
  check_fanout(o.sensory_fanout, s.inter, "sensory fan-out", "inter");
  check_fanout(o.inter_fanout, s.command, "inter fan-out", "command");
  check_fanout(o.motor_fanin, s.command, "motor fan-in", "command");
  const long long pairs = static_cast<long long>(s.command) * s.command;
  require_count(o.recurrent_command_synapses, 0, pairs,
                "the number of recurrent command synapses (distinct command -> command pairs)");
  // A layer's fill-ins add at most max(picked, pickers * count) synapses.
  const auto layer = [](long long pickers, long long count, long long picked) {
    return pickers * count + std::max(picked, pickers * count);
  };
  check_synapse_count(layer(s.sensory, o.sensory_fanout, s.inter) +
                      layer(s.inter, o.inter_fanout, s.command) + o.recurrent_command_synapses +
                      layer(s.motor, o.motor_fanin, s.command));
}

}  // namespace

NcpWiringOptions auto_ncp_options(const AutoNcpOptions& o) {
  require_count(o.units, 3, kMaxGeneratedNeurons, "the number of units");
  require(o.motor >= 1 && o.motor < o.units - 2,
          fmt::format("the number of motor neurons must be from 1 to units - 3 ({}), got {}",
                      o.units - 3, o.motor));
  require(o.sparsity >= 0.1 && o.sparsity <= 1.0,
          fmt::format("the sparsity must be from 0.1 to 1, got {}", o.sparsity));
  // ncps' formulas, int() truncating as Python's.
  const double density = 1.0 - o.sparsity;
  const int inter_and_command = o.units - o.motor;
  const int command = std::max(static_cast<int>(0.4 * inter_and_command), 1);
  const int inter = inter_and_command - command;
  const auto at_least_one = [](double x) { return std::max(static_cast<int>(x), 1); };
  NcpWiringOptions n;
  n.sizes = {o.sensory, inter, command, o.motor};
  n.sensory_fanout = at_least_one(inter * density);
  n.inter_fanout = at_least_one(command * density);
  n.recurrent_command_synapses = at_least_one(command * density * 2);
  n.motor_fanin = at_least_one(command * density);
  n.initial = o.initial;
  n.naming = o.naming;
  return n;
}

Circuit generate_ncp_wiring(const NcpWiringOptions& o, std::uint64_t seed) {
  check_ncp(o);
  Circuit circuit = make_neurons(o.sizes, o.naming, o.initial, fmt::format("ncp-{}", seed));
  Random rng(seed);
  SynapseMaker add(circuit, o.initial, rng, 0.5);  // ncps: choice([-1, 1])
  const auto sensory = circuit.neurons_with_role(Role::sensory);
  const auto inter = circuit.neurons_with_role(Role::inter);
  const auto command = circuit.neurons_with_role(Role::command);
  const auto motor = circuit.neurons_with_role(Role::motor);
  connect_layers(sensory, inter, o.sensory_fanout, rng, add);
  connect_layers(inter, command, o.inter_fanout, rng, add);
  const auto c = static_cast<std::int64_t>(command.size());
  for (const auto pair : sample_distinct(c * c, o.recurrent_command_synapses, rng))
    add(command[static_cast<std::size_t>(pair / c)], command[static_cast<std::size_t>(pair % c)]);
  connect_layers(motor, command, o.motor_fanin, rng,
                 [&](int target, int source) { add(source, target); });
  return circuit;
}

Circuit generate_auto_ncp(const AutoNcpOptions& o, std::uint64_t seed) {
  Circuit circuit = generate_ncp_wiring(auto_ncp_options(o), seed);
  circuit.name = fmt::format("auto-ncp-{}", seed);
  return circuit;
}

Circuit generate_random_circuit(const RandomCircuitOptions& o, std::uint64_t seed) {
  check_sizes(o.sizes, 0);
  check_initial(o.initial);
  const long long n = o.sizes.total();
  const long long targets_count = n - o.sizes.sensory;
  // The chemical pairs alone can hold this many, so the redraws below always end.
  require_count(o.synapses, 0, std::min(n * targets_count, kMaxGeneratedSynapses),
                "the number of synapses (at most neurons x non-sensory neurons)");
  Circuit circuit = make_neurons(o.sizes, o.naming, o.initial, fmt::format("random-{}", seed));
  std::vector<int> targets;
  for (int i = 0; i < circuit.size(); ++i)
    if (circuit.neurons()[i].role != Role::sensory) targets.push_back(i);
  Random rng(seed);
  std::unordered_set<std::uint64_t> pairs;
  constexpr std::array kinds{SynapseKind::excitatory, SynapseKind::inhibitory,
                             SynapseKind::gap_junction};
  for (int added = 0; added < o.synapses;) {
    // As the original: source, target, kind; a pair it would have repeated (ncp refuses
    // duplicates) or a gap junction onto itself is drawn again.
    const auto source = static_cast<int>(rng.below(static_cast<std::uint64_t>(n)));
    const int target = targets[rng.below(targets.size())];
    const SynapseKind kind = kinds[rng.below(kinds.size())];
    const bool gap = kind == SynapseKind::gap_junction;
    if (gap && source == target) continue;
    if (!pairs.insert(pair_key(source, target, gap)).second) continue;
    const double weight = draw_weight(o.initial.weight, rng);
    circuit.add_synapse({source, target, kind, weight, o.initial.sigma});
    ++added;
  }
  return circuit;
}

Circuit generate_full_circuit(const FullCircuitOptions& o, std::uint64_t seed) {
  check_sizes(o.sizes, 0);
  check_initial(o.initial);
  const long long n = o.sizes.total();
  const long long targets_count = n - o.sizes.sensory;
  check_synapse_count(n * targets_count - (o.self_connections ? 0 : targets_count));
  Circuit circuit = make_neurons(o.sizes, o.naming, o.initial, fmt::format("full-{}", seed));
  Random rng(seed);
  SynapseMaker add(circuit, o.initial, rng, 2.0 / 3.0);  // ncps: choice([-1, 1, 1])
  for (int target = 0; target < circuit.size(); ++target) {
    if (circuit.neurons()[target].role == Role::sensory) continue;
    for (int source = 0; source < circuit.size(); ++source)
      if (source != target || o.self_connections) add(source, target);
  }
  return circuit;
}

Circuit with_parameters_drawn(const Circuit& circuit, std::uint64_t seed) {
  Random random(seed);
  std::vector<double> theta;
  for (const auto& p : circuit.parameter_layout())
    theta.push_back(random.uniform(p.bounds.lower, p.bounds.upper));
  Circuit drawn = circuit;
  drawn.set_parameters(theta);
  return drawn;
}

}  // namespace ncp
