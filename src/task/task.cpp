#include "ncp/task.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <locale>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "task/overrides.hpp"
#include "task/table_reader.hpp"
#include "util/embedded.hpp"
#include "util/text.hpp"

namespace ncp {
namespace {

using namespace task_file;

// `bound = b` (symmetric) or `lower`/`upper`.
std::pair<double, double> read_bounds(TableReader& r, bool one_sided) {
  if (r.has("bound")) {
    const double b = r.get_number("bound", std::nullopt, 0, kMaxMappingBound, true);
    return {-b, b};
  }
  const double upper = r.get_number("upper", std::nullopt, 0, kMaxMappingBound, true);
  const double lower =
      one_sided ? -upper : r.get_number("lower", std::nullopt, -kMaxMappingBound, 0);
  if (!(lower < 0))
    r.fail_on({"lower"}, fmt::format("'{}' must be below 0, got {}", r.path("lower"), lower));
  return {lower, upper};
}

// search.refine_std_scale in (0, 1], and with a scale below 1 the level it starts at.
void read_refinement(TableReader& r, SearchSettings& s) {
  s.refine_std_scale = r.get_number("refine_std_scale", s.refine_std_scale, 0, 1, true);
  if (r.has("refine_objective"))
    s.refine_objective = r.get_number("refine_objective", std::nullopt, -kMaxReturn, kMaxReturn);
  else if (s.refine_std_scale != 1)
    r.fail_on({"refine_std_scale"},
              fmt::format("'{}' needs '{}' (the objective estimate from which on the stds are "
                          "scaled)",
                          r.path("refine_std_scale"), r.path("refine_objective")));
}

// search.step_success_rate in [0, 0.5] (0: off) and the scale's range around 1.
void read_step_adaptation(TableReader& r, SearchSettings& s) {
  s.step_success_rate = r.get_number("step_success_rate", s.step_success_rate, 0, 0.5);
  s.step_scale_min = r.get_number("step_scale_min", s.step_scale_min, 0, 1, true);
  s.step_scale_max = r.get_number("step_scale_max", s.step_scale_max, 1, kMaxStepScale);
}

// search.estimate_rollouts and estimate_filter: both or neither, k at most N.
void read_estimate_sizes(TableReader& r, SearchSettings& s) {
  s.estimate_rollouts = r.get_at_least("estimate_rollouts", s.estimate_rollouts, 0, kMaxEpisodes);
  s.estimate_filter = r.get_at_least("estimate_filter", s.estimate_filter, 0, kMaxEpisodes);
  if ((s.estimate_rollouts > 0) != (s.estimate_filter > 0))
    r.fail_on({"estimate_rollouts", "estimate_filter"},
              fmt::format("'{}' and '{}' go together (0 and 0: the objective's N and k)",
                          r.path("estimate_rollouts"), r.path("estimate_filter")));
  if (s.estimate_filter > s.estimate_rollouts)
    r.fail_on({"estimate_filter", "estimate_rollouts"},
              fmt::format("'{}' (k = {}) cannot exceed '{}' (N = {})", r.path("estimate_filter"),
                          s.estimate_filter, r.path("estimate_rollouts"), s.estimate_rollouts));
}

void read_model(TableReader& r, Task& task) {
  task.solver.dt = r.get_number("dt", task.solver.dt, 0, kMaxDt, true);
  task.solver.unfolds = r.get_at_least("unfolds", task.solver.unfolds, 1, kMaxUnfolds);
  const auto gap = r.get<std::string>("gap_junctions");
  if (gap == "bidirectional")
    task.solver.gap_junctions = GapJunctionMode::bidirectional;
  else if (gap == "one-sided")
    task.solver.gap_junctions = GapJunctionMode::one_sided;
  else
    r.fail_on({"gap_junctions"},
              fmt::format("'{}' must be \"bidirectional\" or \"one-sided\", got \"{}\"",
                          r.path("gap_junctions"), gap));
  const auto precision = r.get_or<std::string>("precision", "float32");
  if (precision == "float32")
    task.solver.precision = Precision::float32;
  else if (precision == "float64")
    task.solver.precision = Precision::float64;
  else
    r.fail_on({"precision"}, fmt::format("'{}' must be \"float32\" or \"float64\", got \"{}\"",
                                         r.path("precision"), precision));
  task.mapping.saturate = r.get<bool>("sensory_saturation");
  task.mapping.motor_v_lo = r.get_number("motor_v_lo", std::nullopt, -kMaxPotential, kMaxPotential);
  task.mapping.motor_v_hi =
      r.get_number("motor_v_hi", task.mapping.motor_v_hi, -kMaxPotential, kMaxPotential);
  if (!(task.mapping.motor_v_hi > task.mapping.motor_v_lo))
    r.fail_on({"motor_v_lo", "motor_v_hi"},
              fmt::format("'{}' must be below '{}'", r.path("motor_v_lo"), r.path("motor_v_hi")));
  task.warmup_step = r.get<bool>("warmup_step");
}

void read_network_noise(TableReader& r, SearchSettings& s) {
  s.network_noise_start =
      r.get_number("network_noise_start", s.network_noise_start, 0, kMaxSearchStd);
  s.network_noise_floor =
      r.get_number("network_noise_floor", s.network_noise_floor, 0, kMaxSearchStd);
  s.network_noise_cap = r.get_number("network_noise_cap", s.network_noise_cap, 0, kMaxSearchStd);
  s.network_initial_std =
      r.get_number("network_initial_std", s.network_initial_std, 0, kMaxSearchStd);
  if (!(s.network_noise_floor <= s.network_noise_start &&
        s.network_noise_start <= s.network_noise_cap))
    r.fail_on({"network_noise_floor", "network_noise_start", "network_noise_cap"},
              fmt::format("'{}' <= '{}' <= '{}' must hold", r.path("network_noise_floor"),
                          r.path("network_noise_start"), r.path("network_noise_cap")));
}

void read_search(TableReader& r, Task& task) {
  auto& s = task.search;
  if (r.has("method")) {
    const auto name = r.get<std::string>("method");
    const auto method = search_method_from_string(name);
    if (!method)
      r.fail(r.node_or_table("method"),
             fmt::format("'{}' must be \"paper\" or \"restarts\", got \"{}\"", r.path("method"),
                         name));
    s.method = *method;
  }
  s.reevaluate = r.get_or("reevaluate", s.reevaluate);
  if (r.has("early_rejection")) s.early_rejection = r.get<bool>("early_rejection");
  if (r.has("common_seeds")) s.common_seeds = r.get<bool>("common_seeds");
  if (r.has("lane_sharing")) s.lane_sharing = r.get<bool>("lane_sharing");
  if (r.has("confirm_episodes"))
    s.confirm_episodes = r.get_at_least("confirm_episodes", std::nullopt, 0, kMaxEpisodes);
  s.restart_patience = r.get_at_least("restart_patience", s.restart_patience, 1);
  s.restart_min_gain = r.get_number("restart_min_gain", s.restart_min_gain, 0, 1);
  s.restart_patience_growth =
      r.get_number("restart_patience_growth", s.restart_patience_growth, 1, kMaxPatienceGrowth);
  s.restart_from_elite = r.get_or("restart_from_elite", s.restart_from_elite);
  read_refinement(r, s);
  read_step_adaptation(r, s);
  read_estimate_sizes(r, s);
  s.stop_when_solved = r.get_or("stop_when_solved", s.stop_when_solved);
  if (s.stop_when_solved && s.method != SearchMethod::restarts)
    r.fail_on({"stop_when_solved", "method"},
              fmt::format("'{}' needs method \"restarts\" (method \"paper\" runs Algorithm 1's "
                          "whole budget and keeps its last theta)",
                          r.path("stop_when_solved")));
  s.iterations = r.get_at_least("iterations", s.iterations, 0);
  s.agents = r.get_at_least("agents", s.agents, 1, kMaxAgents);
  s.stall_limit = r.get_at_least("stall_limit", s.stall_limit, 1);
  s.eval_interval = r.get_at_least("eval_interval", s.eval_interval, 1);
  s.eval_episodes = r.get_at_least("eval_episodes", s.eval_episodes, 1, kMaxEpisodes);
  s.perturb_clamped_neurons = r.get_or("perturb_clamped_neurons", s.perturb_clamped_neurons);
  s.projection_std = r.get_number("projection_std", s.projection_std, 0, kMaxSearchStd);
  s.projection_initial_std =
      r.get_number("projection_initial_std", s.projection_initial_std, 0, kMaxSearchStd);
  read_network_noise(r, s);
  for (int k = 0; k < kScheduledKinds; ++k) {
    const auto kind = std::string(to_string(static_cast<ParameterKind>(k)));
    if (!r.has(kind)) continue;
    read_table(r.table(kind), r.origin(), r.path(kind), [&](TableReader& kr) {
      auto& sched = s.schedule[k];
      sched.std_low = kr.get_number("std_low", sched.std_low, 0, kMaxSearchStd);
      sched.std_high = kr.get_number("std_high", sched.std_high, 0, kMaxSearchStd);
      sched.start = kr.get_at_least("start", sched.start, 0, kMaxCount);
      sched.floor = kr.get_at_least("floor", sched.floor, 0, kMaxCount);
      sched.cap = kr.get_at_least("cap", sched.cap, 0, kMaxCount);
      sched.over_cap = kr.get_at_least("over_cap", sched.over_cap, -1, kMaxCount);
      auto& sb = s.symmetry_breaking[k];
      sb.count = kr.get_at_least("symmetry_count", sb.count, 0, kMaxCount);
      sb.std = kr.get_number("symmetry_std", sb.std, 0, kMaxSearchStd);
      if (!(sched.std_low <= sched.std_high) || sched.floor > sched.cap ||
          sched.start < sched.floor || sched.start > sched.cap ||
          (sched.over_cap != -1 && (sched.over_cap < sched.floor || sched.over_cap > sched.cap)))
        kr.fail_on({"std_low", "std_high", "start", "floor", "cap", "over_cap"},
                   fmt::format("[{}]: need std_low <= std_high, floor <= start <= cap, "
                               "floor <= over_cap <= cap (or -1)",
                               r.path(kind)));
    });
  }
  // Off for a start circuit that is already shaped (the noise would undo it): every count 0.
  if (!r.get_or("symmetry_breaking", true))
    for (auto& sb : s.symmetry_breaking) sb.count = 0;
}

// `observation = i` / `action = i`, or `projected = i` (an input or output of the projection).
std::pair<int, bool> read_channel_index(TableReader& r, const char* direct) {
  if (r.has("projected") && r.has(direct))
    r.fail_on({"projected", direct},
              fmt::format("'{}' and '{}': give one of them", r.path(direct), r.path("projected")));
  if (r.has("projected")) return {r.get_at_least("projected", std::nullopt, 0, kMaxIndex), true};
  return {r.get_at_least(direct, std::nullopt, 0, kMaxIndex), false};
}

void read_sensory(TableReader& r, Task& task) {
  SensorySpec spec;
  std::tie(spec.observation, spec.projected) = read_channel_index(r, "observation");
  spec.positive = r.get<std::string>("positive");
  spec.negative = r.get_or<std::string>("negative", "");
  std::tie(spec.lower, spec.upper) = read_bounds(r, spec.negative.empty());
  const auto transform = r.get_or<std::string>("transform", "identity");
  if (transform == "arcsin")
    spec.transform = InputTransform::arcsin;
  else if (transform != "identity")
    r.fail_on({"transform"}, fmt::format("'{}': unknown transform \"{}\" (identity, arcsin)",
                                         r.path("transform"), transform));
  task.sensory.push_back(spec);
}

void read_motor(TableReader& r, Task& task) {
  MotorSpec spec;
  std::tie(spec.action, spec.projected) = read_channel_index(r, "action");
  spec.positive = r.get<std::string>("positive");
  spec.negative = r.get_or<std::string>("negative", "");
  std::tie(spec.lower, spec.upper) = read_bounds(r, spec.negative.empty());
  task.motor.push_back(spec);
}

void read_projection(TableReader& r, Task& task) {
  task.projection.inputs = r.get_at_least("inputs", 0, 0, kMaxIndex);
  task.projection.outputs = r.get_at_least("outputs", 0, 0, kMaxIndex);
}

// Channels and the [projection] table agree: projected channels name existing inputs and
// outputs, and with an output projection every motor channel goes through it.
void check_projected_channels(const Task& task) {
  const auto& p = task.projection;
  const auto fail = [&](const std::string& what) {
    throw Error(fmt::format("{}: {}", task.source, what));
  };
  for (const auto& s : task.sensory)
    if (s.projected && s.observation >= p.inputs)
      fail(
          fmt::format("a [[sensory]] channel reads projected input {}, but [projection] has "
                      "inputs = {}",
                      s.observation, p.inputs));
  for (const auto& m : task.motor) {
    if (m.projected && m.action >= p.outputs)
      fail(
          fmt::format("a [[motor]] channel writes projected output {}, but [projection] has "
                      "outputs = {}",
                      m.action, p.outputs));
    if (!m.projected && p.outputs > 0)
      fail(
          fmt::format("a [[motor]] channel writes action {} directly, but with [projection] "
                      "outputs the actions are the outputs times the projection: use "
                      "'projected = OUTPUT'",
                      m.action));
  }
}

void read_trap(TableReader& r, Task& task) {
  TrapSpec trap;
  trap.mean = r.get_number("mean", std::nullopt, -kMaxReturn, kMaxReturn);
  trap.tolerance = r.get_number("tolerance", trap.tolerance, 0, kMaxReturn);
  trap.meaning = r.get<std::string>("meaning");
  task.success.traps.push_back(trap);
}

void read_shaping(TableReader& s, Task& task) {
  using Kind = ShapingSpec::Kind;
  const auto name = s.get<std::string>("kind");
  constexpr Kind kinds[] = {Kind::none, Kind::centering_bonus, Kind::work_bonus};
  const auto* kind = std::find_if(std::begin(kinds), std::end(kinds),
                                  [&](Kind k) { return to_string(k) == name; });
  if (kind == std::end(kinds))
    s.fail_on({"kind"}, fmt::format("'shaping.kind' must be \"none\", \"centering_bonus\" or "
                                    "\"work_bonus\", got \"{}\"",
                                    name));
  task.shaping.kind = *kind;
  task.shaping.observation = s.get_at_least("observation", 0, 0, kMaxIndex);
  task.shaping.action = s.get_at_least("action", 0, 0, kMaxIndex);
  task.shaping.scale =
      s.get_number("scale", task.shaping.scale, -kMaxShapingScale, kMaxShapingScale);
}

void read_objective(TableReader& o, Task& task) {
  task.objective.rollouts = o.get_at_least("rollouts", std::nullopt, 1, kMaxEpisodes);
  task.objective.filter = o.get_at_least("filter", std::nullopt, 1, kMaxEpisodes);
  if (task.objective.filter > task.objective.rollouts)
    o.fail_on({"filter", "rollouts"},
              fmt::format("objective.filter (k = {}) cannot exceed objective.rollouts (N = {})",
                          task.objective.filter, task.objective.rollouts));
  task.objective.nonpositive_rewards = o.get_or<bool>("nonpositive_rewards", false);
  if (!o.has("max_return")) return;
  // "none" (no bound) is how a run recorded without one is resumed with --set.
  if (!o.node_or_table("max_return").is_string()) {
    task.objective.max_return = o.get_number("max_return", std::nullopt, -kMaxReturn, kMaxReturn);
  } else if (const auto word = o.get<std::string>("max_return"); word != "none") {
    o.fail_on({"max_return"},
              fmt::format("'objective.max_return' must be a number or \"none\", got \"{}\"", word));
  }
}

void read_success(TableReader& s, Task& task) {
  task.success.threshold = s.get_number("threshold", std::nullopt, -kMaxReturn, kMaxReturn);
  task.success.episodes = s.get_at_least("episodes", task.success.episodes, 1, kMaxEpisodes);
  const auto which = s.get_or<std::string>("return", "training");
  if (which == "environment")
    task.success.on_environment_return = true;
  else if (which != "training")
    s.fail_on({"return"}, fmt::format("'success.return' must be \"training\" or "
                                      "\"environment\", got \"{}\"",
                                      which));
  if (s.has("trap") && !s.empty_array("trap"))
    read_each(s, "trap", [&](TableReader& r) { read_trap(r, task); });
}

void read_task(TableReader& r, Task& task) {
  task.name = r.get<std::string>("name");
  task.description = r.get_or<std::string>("description", "");
  task.environment = r.get<std::string>("environment");
  task.circuit = r.get_or<std::string>("circuit", task.circuit);
  task.horizon = r.get_at_least("horizon", std::nullopt, 1, kMaxHorizon);
  const auto in = [&](std::string_view key, auto read) {
    read_table(r.table(key), r.origin(), std::string(key),
               [&](TableReader& table) { read(table, task); });
  };
  in("model", read_model);
  read_each(r, "sensory", [&](TableReader& s) { read_sensory(s, task); });
  read_each(r, "motor", [&](TableReader& m) { read_motor(m, task); });
  if (r.has("projection")) in("projection", read_projection);
  check_projected_channels(task);
  if (r.has("shaping")) in("shaping", read_shaping);
  in("objective", read_objective);
  if (r.has("search")) in("search", read_search);
  in("success", read_success);
}

const detail::EmbeddedFile* builtin_task(std::string_view name) {
  for (const auto& file : detail::embedded_files()) {
    const std::string_view p = file.path;
    if (p.starts_with("tasks/") && p.ends_with(".toml") && p.substr(6, p.size() - 11) == name)
      return &file;
  }
  return nullptr;
}

toml::table parse_toml(std::string_view text, std::string_view source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    // toml++'s descriptions may span lines; ncp's messages are one line (Error escapes the rest).
    std::string description(e.description());
    for (auto& c : description)
      if (c == '\n') c = ' ';
    throw Error(fmt::format("{}:{}:{}: {}", source, e.source().begin.line, e.source().begin.column,
                            detail::trim(description)));
  }
}

// `derived` over `base`: a table merges key by key, anything else (a value, an array, the
// [[sensory]] entries) replaces the base's whole. Nodes are moved, so that each keeps the file
// and line it came from for messages.
void merge_into(toml::table& base, toml::table&& derived) {
  for (auto&& [key, node] : derived) {
    auto* below = base.get(key);
    if (node.is_table() && below && below->is_table())
      merge_into(*below->as_table(), std::move(*node.as_table()));
    else
      base.insert_or_assign(key, std::move(node));
  }
}

constexpr int kMaxBaseDepth = 16;

// The task document of `text` with its `base = "..."` chain resolved: a task file relative to
// the file naming it, else a built-in task (a built-in task's base is a built-in task). The
// sources of the built-in tasks read go to `builtins`.
toml::table resolve_document(std::string_view text, std::string_view source, bool builtin,
                             std::set<std::string>& builtins, int depth = 0) {
  if (builtin) builtins.emplace(source);
  toml::table root = parse_toml(text, source);
  const auto* base_node = root.get("base");
  if (!base_node) return root;
  const auto fail = [&](const std::string& message) -> toml::table {
    throw Error(fmt::format("{}:{}: {}", source, base_node->source().begin.line, message));
  };
  const auto base = base_node->value_exact<std::string>();
  if (!base) return fail("'base' must be a string: a task file or a built-in task's name");
  if (!root.contains("name")) return fail("a task with a 'base' gives its own 'name'");
  if (depth >= kMaxBaseDepth)
    return fail(
        fmt::format("'base' chain longer than {} tasks (a task based on itself?)", kMaxBaseDepth));
  toml::table merged;
  const auto dir = std::filesystem::path(source).parent_path();
  const auto candidate = dir / *base;
  std::error_code ec;
  if (!builtin && std::filesystem::is_regular_file(candidate, ec)) {
    merged =
        resolve_document(read_text_file(candidate), candidate.string(), false, builtins, depth + 1);
  } else if (const auto* file = builtin_task(*base)) {
    merged = resolve_document({file->data, file->size}, file->path, true, builtins, depth + 1);
  } else {
    return fail(fmt::format("base '{}': no such task file{} or built-in task (built-ins: {})",
                            *base, dir.empty() ? "" : fmt::format(" in {}", dir.string()),
                            fmt::join(builtin_task_names(), ", ")));
  }
  root.erase("base");
  merge_into(merged, std::move(root));
  return merged;
}

// The file a node of the document was read from (a base's, or the task's own), else `source`.
std::string file_of(const toml::node* node, std::string_view source) {
  if (node && node->source().path) return *node->source().path;
  return std::string(source);
}

Task read_task_document(std::string_view text, std::string_view source, bool builtin,
                        std::span<const std::string> overrides) {
  std::set<std::string> builtins;
  toml::table root = resolve_document(text, source, builtin, builtins);
  OverrideSources sources;
  for (const auto& o : overrides) apply_override(root, o, sources);
  Task task;
  task.source = std::string(source);
  task.overrides.assign(overrides.begin(), overrides.end());
  const Origin origin{task.source, &sources};
  read_table(root, origin, "", [&](TableReader& r) { read_task(r, task); });
  const auto circuit_file = file_of(root.get("circuit"), source);
  if (!builtins.contains(circuit_file)) {
    // A circuit path in a task file is relative to that file (a base's: to the base's).
    const auto dir = std::filesystem::path(circuit_file).parent_path();
    const auto candidate = dir / task.circuit;
    std::error_code ec;
    if (!dir.empty() && std::filesystem::exists(candidate, ec)) task.circuit = candidate.string();
  }
  return task;
}

// A task file's text, else a built-in task's (whose base is a built-in task too).
struct TaskSource {
  std::string text;
  std::string source;
  bool builtin;
};

TaskSource find_task(std::string_view path_or_name) {
  std::error_code ec;
  const std::filesystem::path path(path_or_name);
  if (std::filesystem::is_regular_file(path, ec))
    return {read_text_file(path), std::string(path_or_name), false};
  if (const auto* file = builtin_task(path_or_name))
    return {std::string(file->data, file->size), file->path, true};
  throw Error(fmt::format("{}: no such task file or built-in task (built-ins: {})", path_or_name,
                          fmt::join(builtin_task_names(), ", ")));
}

void collect_floats(const toml::node& node, std::set<double>& floats) {
  if (const auto* value = node.as_floating_point()) {
    floats.insert(value->get());
  } else if (const auto* table = node.as_table()) {
    for (const auto& [key, child] : *table) collect_floats(child, floats);
  } else if (const auto* array = node.as_array()) {
    for (const auto& child : *array) collect_floats(child, floats);
  }
}

// As toml++ prints a finite float (Debian's build: 17 significant digits, ".0" added to an
// integral one), and the fewest digits that read back as the same double.
std::string float_as_printed(double x) {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out.precision(std::numeric_limits<double>::max_digits10);
  out << x;
  return out.str();
}
std::string with_decimal_point(std::string text) {
  if (text.find_first_of(".eE") == std::string::npos) text += ".0";
  return text;
}

// Every float of `root` in `text` with the fewest digits that read back as it (0.3, not toml++'s
// 0.29999999999999999), so that a resolved task reads as a template: each whole number token
// that is toml++'s text of one of them is replaced (a string holding the very same 17-digit
// token would be too).
std::string with_shortest_floats(const std::string& text, const toml::table& root) {
  std::set<double> floats;
  collect_floats(root, floats);
  std::map<std::string, std::string> shortest;  // toml++'s text -> the shortest
  for (const double x : floats)
    if (std::isfinite(x))
      shortest.emplace(with_decimal_point(float_as_printed(x)),
                       with_decimal_point(fmt::format("{}", x)));
  const auto in_number = [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == 'e' || c == 'E' ||
           c == '-' || c == '+';
  };
  std::string out;
  for (std::size_t i = 0, end = 0; i < text.size(); i = end) {
    end = i + 1;
    if (!in_number(text[i])) {
      out += text[i];
      continue;
    }
    while (end < text.size() && in_number(text[end])) ++end;
    const auto token = text.substr(i, end - i);
    const auto found = shortest.find(token);
    out += found == shortest.end() ? token : found->second;
  }
  return out;
}

}  // namespace

Task parse_task(std::string_view text, std::string_view source,
                std::span<const std::string> overrides) {
  return read_task_document(text, source, false, overrides);
}

Task load_task(std::string_view path_or_name, std::span<const std::string> overrides) {
  const auto found = find_task(path_or_name);
  return read_task_document(found.text, found.source, found.builtin, overrides);
}

std::string resolved_task_text(std::string_view path_or_name) {
  const auto found = find_task(path_or_name);
  // Read as a task first: every key checked, and the circuit found where the file naming it is.
  const Task task = read_task_document(found.text, found.source, found.builtin, {});
  std::set<std::string> builtins;
  toml::table root = resolve_document(found.text, found.source, found.builtin, builtins);
  std::error_code ec;
  if (std::filesystem::is_regular_file(task.circuit, ec))
    root.insert_or_assign("circuit",
                          std::filesystem::absolute(task.circuit).lexically_normal().string());
  std::ostringstream text;
  text << "# " << path_or_name
       << " with its base tasks merged in (ncp tasks --show ... --resolved; comments dropped)\n"
       << root << "\n";
  return with_shortest_floats(text.str(), root);
}

std::vector<std::string> builtin_task_names() {
  std::vector<std::string> names;
  for (const auto& file : detail::embedded_files()) {
    const std::string_view p = file.path;
    if (p.starts_with("tasks/") && p.ends_with(".toml"))
      names.emplace_back(p.substr(6, p.size() - 11));
  }
  return names;
}

std::string builtin_task_text(std::string_view name) {
  const auto* file = builtin_task(name);
  return file ? std::string(file->data, file->size) : std::string();
}

Circuit load_task_circuit(const Task& task) {
  return load_circuit(task.circuit);
}

Circuit load_circuit_for_task(const Task& task, std::string_view circuit) {
  if (circuit.empty()) return load_task_circuit(task);
  if (circuit != "trained") return load_circuit(circuit);
  constexpr std::string_view kPrefix = "trained-";
  std::vector<std::string> tasks_with_one;
  for (const auto& name : builtin_circuit_names()) {
    if (!name.starts_with(kPrefix)) continue;
    if (name.substr(kPrefix.size()) == task.name) return load_circuit(name);
    tasks_with_one.push_back(name.substr(kPrefix.size()));
  }
  throw Error(
      fmt::format("circuit 'trained': ncp has no trained circuit of task '{}' yet (tasks "
                  "with one: {})",
                  task.name, fmt::join(tasks_with_one, ", ")));
}

const TrapSpec* find_trap(const SuccessSpec& success, double final_mean) {
  for (const auto& trap : success.traps)
    if (std::abs(final_mean - trap.mean) <= trap.tolerance) return &trap;
  return nullptr;
}

std::string_view to_string(ShapingSpec::Kind kind) {
  switch (kind) {
    case ShapingSpec::Kind::none:
      return "none";
    case ShapingSpec::Kind::centering_bonus:
      return "centering_bonus";
    case ShapingSpec::Kind::work_bonus:
      return "work_bonus";
  }
  return "?";
}

std::string_view to_string(SearchMethod method) {
  switch (method) {
    case SearchMethod::paper:
      return "paper";
    case SearchMethod::restarts:
      return "restarts";
  }
  return "?";
}

ObjectiveSpec Task::search_objective() const {
  ObjectiveSpec o = objective;
  if (search.sizes_estimates()) {
    o.rollouts = search.estimate_rollouts;
    o.filter = search.estimate_filter;
  }
  return o;
}

int SearchSettings::patience_after(int restarts) const {
  const double window = restart_patience * std::pow(restart_patience_growth, restarts);
  return static_cast<int>(std::lround(std::min(window, 1e9)));
}

std::optional<SearchMethod> search_method_from_string(std::string_view name) {
  for (const auto m : {SearchMethod::paper, SearchMethod::restarts})
    if (to_string(m) == name) return m;
  return std::nullopt;
}

}  // namespace ncp
