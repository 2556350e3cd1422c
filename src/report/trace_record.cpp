// Recording an episode trace (the writer and reader, without the simulator, are trace.cpp).
#include "ncp/report.hpp"

namespace ncp::report {

Trace record_trace(const Task& task, const Circuit& circuit, std::uint64_t seed,
                   EpisodeResult* result) {
  return record_trace(task, Trainable(circuit), seed, result);
}

Trace record_trace(const Task& task, const Trainable& policy, std::uint64_t seed,
                   EpisodeResult* result) {
  const Evaluator evaluator(task, policy);
  Trace trace;
  trace.observation_size = evaluator.sizes().observation;
  trace.action_size = evaluator.sizes().action;
  trace.neuron_names = policy.activity_names();
  const auto episode = evaluator.episode(seed, [&trace](const StepRecord& r) {
    trace.steps.push_back(r.step);
    trace.observations.emplace_back(r.observation.begin(), r.observation.end());
    trace.actions.emplace_back(r.action.begin(), r.action.end());
    trace.potentials.emplace_back(r.potentials.begin(), r.potentials.end());
    trace.rewards.push_back(r.reward);
    trace.training_rewards.push_back(r.training_reward);
  });
  if (result) *result = episode;
  return trace;
}

}  // namespace ncp::report
