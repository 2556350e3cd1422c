// A run directory's own record of its command (run.json), for `ncp train --out DIR --resume`.
#include <fmt/format.h>

#include <limits>
#include <nlohmann/json.hpp>
#include <utility>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/network.hpp"
#include "ncp/search.hpp"
#include "search/run_identity.hpp"

namespace ncp {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const json& field(const json& run, const char* key, const fs::path& file) {
  const auto it = run.find(key);
  if (it == run.end())
    throw Error(fmt::format("{}: the run file has no \"{}\"", file.string(), key));
  return *it;
}

template <typename T>
T number(const json& run, const char* key, const fs::path& file) {
  const auto& value = field(run, key, file);
  if (!value.is_number_integer() || value.get<std::int64_t>() < 0 ||
      value.get<std::uint64_t>() > std::numeric_limits<T>::max())
    throw Error(fmt::format("{}: \"{}\" must be a nonnegative integer, got {}", file.string(), key,
                            value.dump()));
  return value.get<T>();
}

// Built-in tasks record their embedded path (tasks/NAME.toml): load them by name, so that the
// run can be resumed from any directory.
std::string task_to_load(const json& run, const fs::path& file) {
  const auto& source = field(run, "task_source", file);
  if (!source.is_string())
    throw Error(fmt::format("{}: \"task_source\" must be a string", file.string()));
  const auto path = source.get<std::string>();
  const auto name = run.value("task", std::string());
  if (path == "tasks/" + name + ".toml" && !builtin_task_text(name).empty()) return name;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw Error(fmt::format(
        "{}: the run's task file {} is not found from here: resume from the directory the run "
        "was started in, or give the task",
        file.string(), path));
  return path;
}

// `--set KEY=VALUE` with a recorded value: JSON's scalars are TOML's.
std::string assignment(const std::string& key, const json& value) {
  return key + "=" + value.dump();
}

// The assignments that give `loaded` the recorded settings. A channel's bounds are recorded as
// lower and upper; symmetric ones are set as `bound`, the key the task files use for them.
std::vector<std::string> differences(const json& loaded, const json& recorded) {
  std::vector<std::string> set;
  for (const auto& [key, off] : detail::kNamedOnlyWhenOn)
    if (loaded.contains(key) && !recorded.contains(key)) set.emplace_back(off);
  for (const auto& [key, value] : recorded.items()) {
    if (loaded.value(key, json()) == value) continue;
    const auto dot = key.rfind('.');
    const auto channel = key.substr(0, dot + 1), name = key.substr(dot + 1);
    const bool bound = key.ends_with("].lower") || key.ends_with("].upper");
    const json lower = recorded.value(channel + "lower", json()),
               upper = recorded.value(channel + "upper", json());
    if (bound && lower.is_number() && upper.is_number() &&
        lower.get<double>() == -upper.get<double>()) {
      if (name == "upper") set.push_back(assignment(channel + "bound", upper));
      continue;
    }
    set.push_back(assignment(key, value));
  }
  return set;
}

// The settings that differ between the run's record and the task it would now resume with.
std::string mismatches(const json& recorded, const json& restored) {
  std::string list;
  const auto add = [&](const std::string& key) {
    list += fmt::format("{}{} = {} (the task gives {})", list.empty() ? "" : ", ", key,
                        recorded.value(key, json()).dump(), restored.value(key, json()).dump());
  };
  for (const auto& [key, value] : recorded.items())
    if (restored.value(key, json()) != value) add(key);
  for (const auto& [key, value] : restored.items())
    if (!recorded.contains(key)) add(key);
  return list;
}

// The settings that a run's identity records for `task`.
json settings_of(const json& run, const Task& task) {
  json settings = detail::resolved_task(task);
  if (run.contains("initial_network")) settings.update(detail::network_settings(task));
  return settings;
}

// The run's own overrides (recorded since 2026-12-23), then whatever restores the recorded
// settings from the task file as it is now; checked setting by setting.
std::vector<std::string> overrides_for(const std::string& source, const json& run,
                                       const fs::path& file) {
  const json& recorded = run["settings"];
  std::vector<std::string> overrides;
  for (const auto& o : run.value("overrides", json::array()))
    if (o.is_string()) overrides.push_back(o.get<std::string>());
  std::string problem;
  try {
    const auto added = differences(settings_of(run, load_task(source, overrides)), recorded);
    overrides.insert(overrides.end(), added.begin(), added.end());
    problem = mismatches(recorded, settings_of(run, load_task(source, overrides)));
  } catch (const Error& e) {
    problem = e.what();
  }
  if (!problem.empty())
    throw Error(
        fmt::format("{}: the run's settings cannot be restored from {}: {}; give the "
                    "run's task and settings",
                    file.string(), source, problem));
  return overrides;
}

Trainable recorded_policy(const json& run, const fs::path& file) {
  const auto text = [&](const char* key) {
    const auto& value = field(run, key, file);
    if (!value.is_string())
      throw Error(fmt::format("{}: \"{}\" must be a string", file.string(), key));
    return value.get<std::string>();
  };
  const auto source = file.string();
  if (run.contains("initial_network")) return parse_network(text("initial_network"), source);
  return parse_ncp(text("initial_circuit"), source);
}

}  // namespace

RecordedRun read_recorded_run(const fs::path& dir) {
  const auto file = dir / "run.json";
  std::error_code ec;
  if (!fs::exists(file, ec))
    throw Error(fmt::format("resume: {} holds no run to resume (no run.json)", dir.string()));
  json run;
  try {
    run = detail::with_settings_of_older_runs(json::parse(read_text_file(file)));
  } catch (const json::exception& e) {
    throw Error(fmt::format("{}: not a valid run file: {}", file.string(), e.what()));
  }
  if (!run.is_object() || !run.contains("settings") || !run["settings"].is_object())
    throw Error(fmt::format("{}: not a run file (no \"settings\" object)", file.string()));
  RecordedRun r;
  r.task_source = task_to_load(run, file);
  r.overrides = overrides_for(r.task_source, run, file);
  r.task = load_task(r.task_source, r.overrides);
  r.initial = recorded_policy(run, file);
  r.seed = number<std::uint64_t>(run, "seed", file);
  r.agents = number<int>(run, "agents", file);
  r.iterations = number<int>(run, "iterations", file);
  return r;
}

}  // namespace ncp
