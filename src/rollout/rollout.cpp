#include "ncp/rollout.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "ncp/random.hpp"

namespace ncp {
namespace {

Interface interface_for(const Task& task, const Circuit& circuit, const EnvironmentFactory& make) {
  return make_interface(task, circuit, *make());
}

double shaping_bonus(const ShapingSpec& shaping, double reward, std::span<const double> obs) {
  if (shaping.kind != ShapingSpec::Kind::centering_bonus || !(reward > 0)) return 0;
  return shaping.scale * (1.0 - std::abs(obs[shaping.observation]));
}

}  // namespace

ReturnStats summarize(std::span<const double> values) {
  ReturnStats s;
  if (values.empty()) return s;
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  double squares = 0;
  for (double v : values) squares += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(squares / static_cast<double>(values.size()));
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  s.min = *lo;
  s.max = *hi;
  return s;
}

double mean_of_worst(std::span<const double> values, int k) {
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  const auto n = std::clamp<std::size_t>(static_cast<std::size_t>(k), 1, sorted.size());
  return std::accumulate(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n), 0.0) /
         static_cast<double>(n);
}

Evaluator::Evaluator(const Task& task, const Circuit& circuit, EnvironmentFactory factory)
    : task_(task),
      factory_(factory ? std::move(factory) : environment_factory(task.environment)),
      circuit_(circuit),
      interface_(interface_for(task, circuit, factory_)) {}

EpisodeResult Evaluator::episode(std::uint64_t seed, const StepObserver& observer) const {
  auto env = factory_();
  Policy policy(circuit_, interface_, task_.solver);
  std::vector<double> observation(env->observation_size()), previous(observation.size());
  std::vector<double> action(env->action_size());
  env->reset(seed, observation);
  if (task_.warmup_step) policy.step(observation, action);
  EpisodeResult result;
  const int limit = task_.horizon;
  while (result.steps < limit) {
    policy.step(observation, action);
    if (observer) previous = observation;
    const auto outcome = env->step(action, observation);
    const double bonus = shaping_bonus(task_.shaping, outcome.reward, observation);
    ++result.steps;
    result.environment_return += outcome.reward;
    result.training_return += outcome.reward + bonus;
    if (observer)
      observer({result.steps, previous, action, outcome.reward, outcome.reward + bonus,
                policy.potentials()});
    if (outcome.terminated || outcome.truncated) {
      result.terminated = outcome.terminated;
      break;
    }
  }
  return result;
}

std::vector<EpisodeResult> Evaluator::episodes(std::span<const std::uint64_t> seeds) const {
  std::vector<EpisodeResult> results(seeds.size());
  tbb::parallel_for(std::size_t{0}, seeds.size(),
                    [&](std::size_t i) { results[i] = episode(seeds[i]); });
  return results;
}

std::vector<std::uint64_t> episode_seeds(std::uint64_t seed, int count) {
  std::vector<std::uint64_t> seeds(count);
  for (int i = 0; i < count; ++i) seeds[i] = derive_seed(seed, {0x65706973ULL, std::uint64_t(i)});
  return seeds;
}

std::vector<double> training_returns(std::span<const EpisodeResult> results) {
  std::vector<double> out;
  for (const auto& r : results) out.push_back(r.training_return);
  return out;
}

std::vector<double> environment_returns(std::span<const EpisodeResult> results) {
  std::vector<double> out;
  for (const auto& r : results) out.push_back(r.environment_return);
  return out;
}

}  // namespace ncp
