// Objective estimates of a population of parameter vectors (ncp/population.hpp).
#include "ncp/population.hpp"

#include <cmath>
#include <memory>

#include <fmt/format.h>

#include "ncp/engine.hpp"
#include "ncp/error.hpp"
#include "ncp/random.hpp"
#include "ncp/rollout.hpp"

namespace ncp {
namespace {

constexpr std::uint64_t kPopulationStream = 0x706f7075ULL;  // "popu"
constexpr int kMaxPopulationEpisodes = 1'000'000;           // as a task's objective.rollouts

// "w of synapse PLM -> AVA", "cm of neuron FWD", "projection entry 4".
std::string describe(const Circuit& circuit, const ParameterInfo& p) {
  if (p.synapse >= 0) {
    const auto& s = circuit.synapses()[static_cast<std::size_t>(p.synapse)];
    return fmt::format("{} of synapse {} -> {}", to_string(p.kind),
                       circuit.neurons()[static_cast<std::size_t>(s.source)].name,
                       circuit.neurons()[static_cast<std::size_t>(s.target)].name);
  }
  if (p.neuron >= 0)
    return fmt::format("{} of neuron {}", to_string(p.kind),
                       circuit.neurons()[static_cast<std::size_t>(p.neuron)].name);
  return fmt::format("projection entry {}", p.entry);
}

int episodes_of(const Task& task, int episodes) {
  if (episodes < 0 || episodes > kMaxPopulationEpisodes)
    throw Error(
        fmt::format("population: episodes must be between 1 and {} (0: the task's "
                    "objective.rollouts, {}), got {}",
                    kMaxPopulationEpisodes, task.objective.rollouts, episodes));
  return episodes == 0 ? task.objective.rollouts : episodes;
}

}  // namespace

Circuit population_circuit(const Task& task, const Circuit& circuit,
                           const EnvironmentFactory& environment) {
  if (!task.projection.used()) return circuit;
  const auto env = environment ? environment() : make_environment(task.environment);
  return with_task_projection(task, circuit, env->sizes());
}

std::uint64_t population_seed(std::uint64_t seed, std::size_t index) {
  return derive_seed(seed, {kPopulationStream, static_cast<std::uint64_t>(index)});
}

void check_population(const ParameterTable& thetas, const Circuit& circuit,
                      std::string_view source) {
  const auto layout = circuit.parameter_layout();
  if (thetas.columns != layout.size())
    throw Error(
        fmt::format("{}: {} columns, but the circuit has {} parameters (one column each, "
                    "in the order of its parameter layout)",
                    source, thetas.columns, layout.size()));
  if (thetas.values.size() != thetas.rows * thetas.columns)
    throw Error(fmt::format("{}: {} values for {} rows of {}", source, thetas.values.size(),
                            thetas.rows, thetas.columns));
  for (std::size_t r = 0; r < thetas.rows; ++r) {
    const auto row = thetas.row(r);
    for (std::size_t c = 0; c < row.size(); ++c) {
      const auto& p = layout[c];
      if (!std::isfinite(row[c]))
        throw Error(fmt::format("{}: row {}, column {} ({}) is {}, not a finite number", source, r,
                                c, describe(circuit, p), row[c]));
      if (!p.bounds.contains(row[c]))
        throw Error(fmt::format("{}: row {}, column {} ({}) is {}, outside its bounds [{}, {}]",
                                source, r, c, describe(circuit, p), row[c], p.bounds.lower,
                                p.bounds.upper));
    }
  }
}

std::vector<double> evaluate_population(const Task& task, const Circuit& circuit,
                                        const ParameterTable& thetas,
                                        const PopulationOptions& options) {
  const int episodes = episodes_of(task, options.episodes);
  const Circuit base = population_circuit(task, circuit, options.environment);
  check_population(thetas, base, "population");
  std::vector<double> objectives(thetas.rows);
  if (thetas.rows == 0) return objectives;
  // One pool for every candidate: environments are made once per thread, not per candidate.
  const auto pool = std::make_shared<EnvironmentPool>(
      options.environment ? options.environment : environment_factory(task.environment));
  const auto common = episode_seeds(options.seed, episodes);
  std::vector<std::unique_ptr<Evaluator>> evaluators;
  std::vector<std::vector<std::uint64_t>> seeds;
  std::vector<EpisodeRequest> requests;
  for (std::size_t r = 0; r < thetas.rows; ++r) {
    Circuit candidate = base;
    candidate.set_parameters(thetas.row(r));
    evaluators.push_back(std::make_unique<Evaluator>(task, candidate, pool));
    seeds.push_back(
        options.common_seeds ? common : episode_seeds(population_seed(options.seed, r), episodes));
  }
  for (std::size_t r = 0; r < thetas.rows; ++r) requests.push_back({evaluators[r].get(), seeds[r]});
  // The candidates' episodes share SIMD blocks (each lane its candidate's circuit), so that a
  // population of one-episode estimates (parking) fills them.
  const auto results = episodes_together(requests, best_isa());
  for (std::size_t r = 0; r < thetas.rows; ++r)
    objectives[r] = mean_of_worst(training_returns(results[r]), task.objective.filter);
  return objectives;
}

}  // namespace ncp
