#include "search/run_identity.hpp"

#include <cmath>

#include "ncp/circuit_io.hpp"

namespace ncp::detail {
namespace {

using nlohmann::json;

void add_search(json& j, const SearchSettings& s) {
  j["search.method"] = to_string(s.method);
  j["search.stall_limit"] = s.stall_limit;
  j["search.reevaluate"] = s.reevaluate;
  j["search.eval_interval"] = s.eval_interval;
  j["search.eval_episodes"] = s.eval_episodes;
  j["search.restart_patience"] = s.restart_patience;
  j["search.restart_min_gain"] = s.restart_min_gain;
  // Only when set (kNamedOnlyWhenOn): the identities of runs from before the setting stay as
  // they were.
  if (s.restart_from_elite) j["search.restart_from_elite"] = true;
  if (s.stop_when_solved) j["search.stop_when_solved"] = true;
  if (s.sizes_estimates()) {
    j["search.estimate_rollouts"] = s.estimate_rollouts;
    j["search.estimate_filter"] = s.estimate_filter;
  }
  if (s.grows_patience()) j["search.restart_patience_growth"] = s.restart_patience_growth;
  if (s.refines()) {
    j["search.refine_objective"] = s.refine_objective;
    j["search.refine_std_scale"] = s.refine_std_scale;
  }
  if (s.adapts_steps()) {
    j["search.step_success_rate"] = s.step_success_rate;
    j["search.step_scale_min"] = s.step_scale_min;
    j["search.step_scale_max"] = s.step_scale_max;
  }
  j["search.early_rejection"] = s.rejects_early();
  j["search.common_seeds"] = s.uses_common_seeds();
  j["search.perturb_clamped_neurons"] = s.perturb_clamped_neurons;
  for (int k = 0; k < kScheduledKinds; ++k) {
    const auto prefix = "search." + std::string(to_string(static_cast<ParameterKind>(k))) + ".";
    const auto& sched = s.schedule[k];
    const auto& sb = s.symmetry_breaking[k];
    j[prefix + "std_low"] = sched.std_low;
    j[prefix + "std_high"] = sched.std_high;
    j[prefix + "start"] = sched.start;
    j[prefix + "floor"] = sched.floor;
    j[prefix + "cap"] = sched.cap;
    j[prefix + "over_cap"] = sched.over_cap;
    j[prefix + "symmetry_count"] = sb.count;
    j[prefix + "symmetry_std"] = sb.std;
  }
}

// Only for tasks with a projection: the identities of runs without one stay as they were.
void add_projection(json& j, const Task& t) {
  if (!t.projection.used()) return;
  j["projection.inputs"] = t.projection.inputs;
  j["projection.outputs"] = t.projection.outputs;
  j["search.projection_std"] = t.search.projection_std;
  j["search.projection_initial_std"] = t.search.projection_initial_std;
  for (std::size_t i = 0; i < t.sensory.size(); ++i)
    j["sensory[" + std::to_string(i) + "].projected"] = t.sensory[i].projected;
  for (std::size_t i = 0; i < t.motor.size(); ++i)
    j["motor[" + std::to_string(i) + "].projected"] = t.motor[i].projected;
}

void add_mapping(json& j, const Task& t) {
  add_projection(j, t);
  for (std::size_t i = 0; i < t.sensory.size(); ++i) {
    const auto& s = t.sensory[i];
    const auto prefix = "sensory[" + std::to_string(i) + "].";
    j[prefix + "observation"] = s.observation;
    j[prefix + "transform"] = s.transform == InputTransform::arcsin ? "arcsin" : "identity";
    j[prefix + "positive"] = s.positive;
    j[prefix + "negative"] = s.negative;
    j[prefix + "lower"] = s.lower;
    j[prefix + "upper"] = s.upper;
  }
  for (std::size_t i = 0; i < t.motor.size(); ++i) {
    const auto& m = t.motor[i];
    const auto prefix = "motor[" + std::to_string(i) + "].";
    j[prefix + "action"] = m.action;
    j[prefix + "positive"] = m.positive;
    j[prefix + "negative"] = m.negative;
    j[prefix + "lower"] = m.lower;
    j[prefix + "upper"] = m.upper;
  }
}

}  // namespace

json network_settings(const Task& task) {
  return {{"search.network_noise_start", task.search.network_noise_start},
          {"search.network_noise_floor", task.search.network_noise_floor},
          {"search.network_noise_cap", task.search.network_noise_cap},
          {"search.network_initial_std", task.search.network_initial_std}};
}

json resolved_task(const Task& t) {
  json j{{"name", t.name},
         {"environment", t.environment},
         {"horizon", t.horizon},
         {"model.warmup_step", t.warmup_step},
         {"model.dt", t.solver.dt},
         {"model.unfolds", t.solver.unfolds},
         {"model.gap_junctions",
          t.solver.gap_junctions == GapJunctionMode::one_sided ? "one-sided" : "bidirectional"},
         {"model.precision", t.solver.precision == Precision::float64 ? "float64" : "float32"},
         {"model.sensory_saturation", t.mapping.saturate},
         {"model.motor_v_lo", t.mapping.motor_v_lo},
         {"model.motor_v_hi", t.mapping.motor_v_hi},
         {"shaping.kind", to_string(t.shaping.kind)},
         {"shaping.observation", t.shaping.observation},
         {"shaping.action", t.shaping.action},
         {"shaping.scale", t.shaping.scale},
         {"objective.rollouts", t.objective.rollouts},
         {"objective.filter", t.objective.filter},
         {"objective.nonpositive_rewards", t.objective.nonpositive_rewards},
         {"success.threshold", t.success.threshold},
         {"success.episodes", t.success.episodes},
         {"success.return", t.success.on_environment_return ? "environment" : "training"}};
  // Only when set (kNamedOnlyWhenOn), as the search settings below.
  if (std::isfinite(t.objective.max_return)) j["objective.max_return"] = t.objective.max_return;
  add_mapping(j, t);
  add_search(j, t.search);
  j["search.confirm_episodes"] = t.search.confirmation_episodes(t.success.episodes);
  return j;
}

// A network's search settings and the network itself; a circuit run's identity stays as it was
// before networks existed.
void add_network(json& j, const Task& task, const Network& network) {
  j["settings"].update(network_settings(task));
  j["policy"] = to_string(network.spec());
  j["initial_network"] = network_text(network);
}

json run_identity(const Task& task, const Trainable& initial, const TrainOptions& o, int agents,
                  int iterations) {
  json j{{"task", task.name},
         {"task_source", task.source},
         {"seed", o.seed},
         {"agents", agents},
         {"iterations", iterations},
         {"rollouts", task.objective.rollouts},
         {"filter", task.objective.filter},
         {"method", to_string(task.search.method)},
         {"settings", resolved_task(task)}};
  if (initial.is_network())
    add_network(j, task, initial.network());
  else
    j["initial_circuit"] = format_ncp(initial.circuit());
  return j;
}

json with_settings_of_older_runs(json recorded) {
  if (!recorded.is_object() || !recorded.contains("settings") || !recorded["settings"].is_object())
    return recorded;
  auto& settings = recorded["settings"];
  // Runs from before the float32 engine (2026-12-18) ran in float64, and resume with
  // --set model.precision=float64.
  if (!settings.contains("model.precision")) settings["model.precision"] = "float64";
  // Runs from before early rejection (2026-12-18) ran every episode to its end.
  if (!settings.contains("search.early_rejection")) settings["search.early_rejection"] = false;
  if (!settings.contains("search.common_seeds")) settings["search.common_seeds"] = false;
  // Runs from before early rejection within episodes (2026-12-22) ran them to their ends.
  if (!settings.contains("objective.nonpositive_rewards"))
    settings["objective.nonpositive_rewards"] = false;
  // Runs from before the confirmation of evaluations (2026-12-21) picked their result by the
  // evaluation alone.
  if (!settings.contains("search.confirm_episodes")) settings["search.confirm_episodes"] = 0;
  // Runs from before the work bonus (2026-12-22) had no shaping action.
  if (!settings.contains("shaping.action")) settings["shaping.action"] = 0;
  return recorded;
}

std::vector<std::string> differing_keys(const json& recorded, const json& current) {
  std::vector<std::string> keys;
  for (const auto& [key, value] : current.items()) {
    if (key == "settings" && value.is_object()) {
      const json before = recorded.value(key, json::object());
      for (const auto& [setting, v] : value.items())
        if (before.value(setting, json()) != v) keys.push_back(setting);
      for (const auto& [setting, v] : before.items())
        if (!value.contains(setting)) keys.push_back(setting);
    } else if (recorded.value(key, json()) != value) {
      keys.push_back(key);
    }
  }
  return keys;
}

}  // namespace ncp::detail
