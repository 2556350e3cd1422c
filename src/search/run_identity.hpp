#pragma once
// What identifies a training run: resuming with anything else would not give its result.
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/search.hpp"
#include "ncp/task.hpp"

namespace ncp::detail {

// Every setting of the task that training depends on, after `--set` and the method, as one
// flat object of dotted keys (so that a difference can be named key by key).
nlohmann::json resolved_task(const Task& task);

// Settings that an identity names only when they are on, each with the assignment that turns
// it off (a run recorded without one ran with it off).
inline constexpr std::pair<const char*, const char*> kNamedOnlyWhenOn[] = {
    {"search.restart_from_elite", "search.restart_from_elite=false"},
    {"search.refine_std_scale", "search.refine_std_scale=1"},
    {"search.restart_patience_growth", "search.restart_patience_growth=1"},
    {"search.estimate_rollouts", "search.estimate_rollouts=0"},
    {"search.estimate_filter", "search.estimate_filter=0"},
    {"search.step_success_rate", "search.step_success_rate=0"},
    {"search.stop_when_solved", "search.stop_when_solved=false"},
    {"objective.max_return", "objective.max_return=none"}};

// The settings of a network's search, which a network run's identity adds to resolved_task's.
nlohmann::json network_settings(const Task& task);

nlohmann::json run_identity(const Task& task, const Trainable& initial, const TrainOptions& options,
                            int agents, int iterations);

// A recorded identity with the settings that runs made before they existed did not name,
// at the values those runs used.
nlohmann::json with_settings_of_older_runs(nlohmann::json recorded);

// The keys whose values differ between a recorded identity and the current one (a key missing
// on one side counts as different).
std::vector<std::string> differing_keys(const nlohmann::json& recorded,
                                        const nlohmann::json& current);

}  // namespace ncp::detail
