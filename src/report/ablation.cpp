#include "ncp/ablation.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "ncp/environment.hpp"
#include "ncp/model.hpp"
#include "ncp/solver.hpp"

namespace ncp {
namespace {

// `task` with every channel naming the neurons it drives in `circuit`, so that a circuit
// mapped in index order (a generated wiring) can be edited by name like any other.
Task with_resolved_names(const Task& task, const Circuit& circuit) {
  const auto env = make_environment(task.environment);
  const Interface io = make_interface(task, circuit, env->sizes());
  const auto name = [&](int neuron) {
    return neuron < 0 ? std::string() : circuit.neurons()[static_cast<std::size_t>(neuron)].name;
  };
  Task named = task;
  for (std::size_t i = 0; i < named.sensory.size(); ++i) {
    named.sensory[i].positive = name(io.sensory()[i].positive);
    named.sensory[i].negative = name(io.sensory()[i].negative);
  }
  for (std::size_t i = 0; i < named.motor.size(); ++i) {
    named.motor[i].positive = name(io.motor()[i].positive);
    named.motor[i].negative = name(io.motor()[i].negative);
  }
  return named;
}

std::string unused_name(const Circuit& circuit, const std::string& base) {
  std::string name = base;
  for (int i = 2; circuit.find(name); ++i) name = fmt::format("{}-{}", base, i);
  return name;
}

ReturnStats returns_of(const Task& task, const Circuit& circuit,
                       std::span<const std::uint64_t> seeds) {
  const auto results = Evaluator(task, circuit).episodes(seeds);
  return summarize(task.success.on_environment_return ? environment_returns(results)
                                                      : training_returns(results));
}

// `named`: a task whose channels name the circuit's neurons (with_resolved_names).
Ablated silenced_in(const Task& named, const Circuit& circuit, int neuron) {
  Ablated a{named, circuit};
  const auto& n = circuit.neurons().at(static_cast<std::size_t>(neuron));
  std::string input_name;  // the unconnected neuron that takes over its input channels
  for (auto& channel : a.task.sensory)
    for (std::string* side : {&channel.positive, &channel.negative}) {
      if (*side != n.name) continue;
      if (input_name.empty()) {
        input_name = unused_name(circuit, "silenced-" + n.name);
        Neuron stand_in;
        stand_in.name = input_name;
        stand_in.role = Role::sensory;
        a.circuit.add_neuron(stand_in);
      }
      *side = input_name;
    }
  a.circuit.set_held_potential(neuron, n.vleak);
  return a;
}

}  // namespace

Ablated with_neuron_silenced(const Task& task, const Circuit& circuit, int neuron) {
  return silenced_in(with_resolved_names(task, circuit), circuit, neuron);
}

Circuit without_synapse(const Circuit& circuit, int synapse) {
  Circuit c = circuit;
  c.set_synapse_value(synapse, &Synapse::weight, 0.0);
  return c;
}

Ablation ablate(const Task& task, const Circuit& circuit, int episodes, std::uint64_t seed) {
  Ablation result;
  result.episodes = episodes;
  result.seed = seed;
  result.environment_return = task.success.on_environment_return;
  const auto seeds = episode_seeds(seed, episodes);
  result.intact = returns_of(task, circuit, seeds);
  const auto effect = [&](int index, const Task& t, const Circuit& c) {
    AblationEffect e{index, returns_of(t, c, seeds), 0};
    e.change = e.returns.mean - result.intact.mean;
    return e;
  };
  // Resolved once: it makes an environment, which one per silenced neuron would repeat.
  const Task named = with_resolved_names(task, circuit);
  for (int i = 0; i < circuit.size(); ++i) {
    const auto silenced = silenced_in(named, circuit, i);
    result.neurons.push_back(effect(i, silenced.task, silenced.circuit));
  }
  for (int s = 0; s < static_cast<int>(circuit.synapses().size()); ++s)
    result.synapses.push_back(effect(s, task, without_synapse(circuit, s)));
  return result;
}

Sensitivity action_sensitivity(const Task& task, const Circuit& circuit, std::uint64_t seed,
                               double epsilon) {
  const Evaluator evaluator(task, circuit);
  std::vector<std::vector<double>> observations, potentials;
  evaluator.episode(seed, [&](const StepRecord& r) {
    observations.emplace_back(r.observation.begin(), r.observation.end());
    potentials.emplace_back(r.potentials.begin(), r.potentials.end());
  });
  const Interface& io = evaluator.interface();
  const Model model(circuit, io.clamped_neurons(), task.solver);
  const Solver solver(model);
  Sensitivity s;
  s.steps = std::max(0, static_cast<int>(observations.size()) - 1);
  s.actions = io.action_size();
  s.neurons = circuit.size();
  s.values.assign(static_cast<std::size_t>(s.steps) * s.actions * s.neurons, 0.0);
  s.mean_magnitude.assign(static_cast<std::size_t>(s.actions) * s.neurons, 0.0);
  std::vector<double> clamp(io.clamped_neurons().size()), scratch(circuit.size());
  std::vector<double> plus(s.actions), minus(s.actions), state;
  const auto action_from = [&](int neuron, double delta, int step, std::vector<double>& action) {
    state = potentials[static_cast<std::size_t>(step)];
    state[static_cast<std::size_t>(neuron)] += delta;
    solver.advance(state, clamp, scratch);
    io.decode(state, action);
  };
  for (int t = 0; t < s.steps; ++t) {
    io.encode(observations[static_cast<std::size_t>(t) + 1], clamp);
    for (int j = 0; j < s.neurons; ++j) {
      if (!model.integrated(j)) continue;  // overwritten or fixed: the action cannot answer
      action_from(j, epsilon, t, plus);
      action_from(j, -epsilon, t, minus);
      for (int a = 0; a < s.actions; ++a) {
        const double d = (plus[a] - minus[a]) / (2 * epsilon);
        s.values[(static_cast<std::size_t>(t) * s.actions + a) * s.neurons + j] = d;
        s.mean_magnitude[static_cast<std::size_t>(a) * s.neurons + j] += std::abs(d) / s.steps;
      }
    }
  }
  return s;
}

std::string synapse_label(const Circuit& circuit, int synapse) {
  const auto& s = circuit.synapses().at(static_cast<std::size_t>(synapse));
  const auto& n = circuit.neurons();
  return fmt::format("{} -> {} ({})", n[static_cast<std::size_t>(s.source)].name,
                     n[static_cast<std::size_t>(s.target)].name, to_string(s.kind));
}

}  // namespace ncp
