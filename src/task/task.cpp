#include "ncp/task.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <cmath>
#include <set>

#include "ncp/circuit_io.hpp"
#include "ncp/embedded.hpp"
#include "ncp/error.hpp"
#include "util/text.hpp"

namespace ncp {
namespace {

// Reads one TOML table strictly: every key must be consumed, required keys must exist,
// and every error names the file, line and dotted key.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string source, std::string prefix)
      : table_(table), source_(std::move(source)), prefix_(std::move(prefix)) {}

  ~TableReader() noexcept(false) {
    if (std::uncaught_exceptions() > 0) return;
    for (const auto& [key, node] : table_)
      if (!used_.count(std::string(key.str())))
        fail(node, fmt::format("unknown key '{}'", path(key.str())));
  }
  TableReader(const TableReader&) = delete;
  TableReader& operator=(const TableReader&) = delete;

  bool has(std::string_view key) const { return table_.contains(key); }

  template <typename T>
  T get(std::string_view key) {
    const auto* node = table_.get(key);
    if (!node) fail(table_, fmt::format("missing key '{}'", path(key)));
    return convert<T>(*node, key);
  }
  template <typename T>
  T get_or(std::string_view key, T fallback) {
    return has(key) ? get<T>(key) : fallback;
  }
  double get_positive(std::string_view key, double fallback) {
    const double v = get_or(key, fallback);
    if (!(v > 0)) fail(node_or_table(key), fmt::format("'{}' must be positive", path(key)));
    return v;
  }
  // A required integer when `fallback` is empty.
  int get_at_least(std::string_view key, std::optional<int> fallback, int minimum) {
    const int v = fallback ? get_or(key, *fallback) : get<int>(key);
    if (v < minimum)
      fail(node_or_table(key),
           fmt::format("'{}' must be at least {}, got {}", path(key), minimum, v));
    return v;
  }
  const toml::node& node_or_table(std::string_view key) const {
    const auto* node = table_.get(key);
    return node ? *node : static_cast<const toml::node&>(table_);
  }
  const toml::table& table(std::string_view key) {
    const auto* node = table_.get(key);
    if (!node) fail(table_, fmt::format("missing table [{}]", path(key)));
    used_.insert(std::string(key));
    if (!node->is_table()) fail(*node, fmt::format("'{}' must be a table", path(key)));
    return *node->as_table();
  }
  const toml::array& array_of_tables(std::string_view key) {
    const auto* node = table_.get(key);
    if (!node) fail(table_, fmt::format("missing [[{}]] entries", path(key)));
    used_.insert(std::string(key));
    if (!node->is_array_of_tables() || node->as_array()->empty())
      fail(*node, fmt::format("'{}' must be one or more [[{}]] tables", path(key), path(key)));
    return *node->as_array();
  }
  std::string path(std::string_view key) const {
    return prefix_.empty() ? std::string(key) : fmt::format("{}.{}", prefix_, key);
  }
  const std::string& source() const { return source_; }
  [[noreturn]] void fail(const toml::node& node, const std::string& message) const {
    const auto line = node.source().begin.line;
    if (line > 0) throw Error(fmt::format("{}:{}: {}", source_, line, message));
    throw Error(fmt::format("{}: {}", source_, message));
  }

 private:
  template <typename T>
  T convert(const toml::node& node, std::string_view key) {
    used_.insert(std::string(key));
    if constexpr (std::is_same_v<T, double>) {
      if (auto v = node.value<double>(); v && node.is_number()) {
        // nan and inf are TOML numbers, but no setting means anything with them (they used to
        // reach circuit files that could not be read back).
        if (!std::isfinite(*v)) fail(node, fmt::format("'{}' must be a finite number", path(key)));
        return *v;
      }
      fail(node, fmt::format("'{}' must be a number", path(key)));
    } else if constexpr (std::is_same_v<T, int>) {
      if (auto v = node.value_exact<int64_t>()) {
        if (*v < -(1LL << 31) || *v >= (1LL << 31))
          fail(node, fmt::format("'{}' is out of range", path(key)));
        return static_cast<int>(*v);
      }
      fail(node, fmt::format("'{}' must be an integer", path(key)));
    } else if constexpr (std::is_same_v<T, bool>) {
      if (auto v = node.value_exact<bool>()) return *v;
      fail(node, fmt::format("'{}' must be true or false", path(key)));
    } else {
      if (auto v = node.value_exact<std::string>()) return *v;
      fail(node, fmt::format("'{}' must be a string", path(key)));
    }
  }

  const toml::table& table_;
  std::string source_;
  std::string prefix_;
  std::set<std::string> used_;
};

// `bound = b` (symmetric) or `lower`/`upper`.
std::pair<double, double> read_bounds(TableReader& r, bool one_sided) {
  if (r.has("bound")) {
    const double b = r.get<double>("bound");
    if (!(b > 0))
      throw Error(fmt::format("{}: '{}' must be positive", r.source(), r.path("bound")));
    return {-b, b};
  }
  const double upper = r.get<double>("upper");
  const double lower = one_sided ? -upper : r.get<double>("lower");
  if (!(lower < 0 && upper > 0))
    throw Error(
        fmt::format("{}: {}: bounds must satisfy lower < 0 < upper", r.source(), r.path("upper")));
  return {lower, upper};
}

void read_model(TableReader& r, Task& task) {
  task.solver.dt = r.get_positive("dt", task.solver.dt);
  task.solver.unfolds = r.get_at_least("unfolds", task.solver.unfolds, 1);
  if (task.solver.unfolds > kMaxUnfolds)
    r.fail(r.node_or_table("unfolds"),
           fmt::format("'{}' must be at most {}, got {}", r.path("unfolds"), kMaxUnfolds,
                       task.solver.unfolds));
  const auto gap = r.get<std::string>("gap_junctions");
  if (gap == "bidirectional")
    task.solver.gap_junctions = GapJunctionMode::bidirectional;
  else if (gap == "one-sided")
    task.solver.gap_junctions = GapJunctionMode::one_sided;
  else
    throw Error(fmt::format(
        "{}: model.gap_junctions must be \"bidirectional\" or \"one-sided\", got \"{}\"",
        r.source(), gap));
  task.mapping.saturate = r.get<bool>("sensory_saturation");
  task.mapping.motor_v_lo = r.get<double>("motor_v_lo");
  task.mapping.motor_v_hi = r.get_or("motor_v_hi", task.mapping.motor_v_hi);
  if (!(task.mapping.motor_v_hi > task.mapping.motor_v_lo))
    throw Error(fmt::format("{}: model.motor_v_lo must be below model.motor_v_hi", r.source()));
  task.warmup_step = r.get<bool>("warmup_step");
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
  s.restart_patience = r.get_at_least("restart_patience", s.restart_patience, 1);
  s.restart_min_gain = r.get_or("restart_min_gain", s.restart_min_gain);
  if (!(s.restart_min_gain >= 0 && s.restart_min_gain <= 1))
    r.fail(r.node_or_table("restart_min_gain"),
           fmt::format("'{}' must be between 0 and 1", r.path("restart_min_gain")));
  s.iterations = r.get_at_least("iterations", s.iterations, 0);
  s.agents = r.get_at_least("agents", s.agents, 1);
  s.stall_limit = r.get_at_least("stall_limit", s.stall_limit, 1);
  s.eval_interval = r.get_at_least("eval_interval", s.eval_interval, 1);
  s.eval_episodes = r.get_at_least("eval_episodes", s.eval_episodes, 1);
  s.perturb_clamped_neurons = r.get_or("perturb_clamped_neurons", s.perturb_clamped_neurons);
  for (int k = 0; k < kParameterKinds; ++k) {
    const auto kind = std::string(to_string(static_cast<ParameterKind>(k)));
    if (!r.has(kind)) continue;
    TableReader kr(r.table(kind), r.source(), r.path(kind));
    auto& sched = s.schedule[k];
    sched.std_low = kr.get_or("std_low", sched.std_low);
    sched.std_high = kr.get_or("std_high", sched.std_high);
    sched.start = kr.get_at_least("start", sched.start, 0);
    sched.floor = kr.get_at_least("floor", sched.floor, 0);
    sched.cap = kr.get_at_least("cap", sched.cap, 0);
    sched.over_cap = kr.get_at_least("over_cap", sched.over_cap, -1);
    auto& sb = s.symmetry_breaking[k];
    sb.count = kr.get_at_least("symmetry_count", sb.count, 0);
    sb.std = kr.get_or("symmetry_std", sb.std);
    if (!(sched.std_low >= 0 && sched.std_low <= sched.std_high) || sched.floor > sched.cap ||
        sched.start < sched.floor || sched.start > sched.cap || sb.std < 0 ||
        (sched.over_cap != -1 && (sched.over_cap < sched.floor || sched.over_cap > sched.cap)))
      throw Error(
          fmt::format("{}: [{}]: need 0 <= std_low <= std_high, floor <= start <= cap, "
                      "floor <= over_cap <= cap (or -1), symmetry_std >= 0",
                      r.source(), r.path(kind)));
  }
}

void read_sensory(const toml::array& entries, const std::string& source, Task& task) {
  for (std::size_t i = 0; i < entries.size(); ++i) {
    TableReader r(*entries[i].as_table(), source, fmt::format("sensory[{}]", i));
    SensorySpec spec;
    spec.observation = r.get_at_least("observation", std::nullopt, 0);
    spec.positive = r.get<std::string>("positive");
    spec.negative = r.get_or<std::string>("negative", "");
    std::tie(spec.lower, spec.upper) = read_bounds(r, spec.negative.empty());
    const auto transform = r.get_or<std::string>("transform", "identity");
    if (transform == "arcsin")
      spec.transform = InputTransform::arcsin;
    else if (transform != "identity")
      throw Error(fmt::format("{}: {}: unknown transform \"{}\" (identity, arcsin)", source,
                              r.path("transform"), transform));
    task.sensory.push_back(spec);
  }
}

void read_motor(const toml::array& entries, const std::string& source, Task& task) {
  for (std::size_t i = 0; i < entries.size(); ++i) {
    TableReader r(*entries[i].as_table(), source, fmt::format("motor[{}]", i));
    MotorSpec spec;
    spec.action = r.get_at_least("action", std::nullopt, 0);
    spec.positive = r.get<std::string>("positive");
    spec.negative = r.get_or<std::string>("negative", "");
    std::tie(spec.lower, spec.upper) = read_bounds(r, spec.negative.empty());
    task.motor.push_back(spec);
  }
}

void read_traps(const toml::array& entries, const std::string& source, Task& task) {
  for (std::size_t i = 0; i < entries.size(); ++i) {
    TableReader r(*entries[i].as_table(), source, fmt::format("success.trap[{}]", i));
    TrapSpec trap;
    trap.mean = r.get<double>("mean");
    trap.tolerance = r.get_or("tolerance", trap.tolerance);
    if (!(trap.tolerance >= 0))
      r.fail(r.node_or_table("tolerance"),
             fmt::format("'{}' must be at least 0", r.path("tolerance")));
    trap.meaning = r.get<std::string>("meaning");
    task.success.traps.push_back(trap);
  }
}

void read_task(const toml::table& root, const std::string& source, Task& task) {
  TableReader r(root, source, "");
  task.name = r.get<std::string>("name");
  task.description = r.get_or<std::string>("description", "");
  task.environment = r.get<std::string>("environment");
  task.circuit = r.get_or<std::string>("circuit", task.circuit);
  task.horizon = r.get_at_least("horizon", std::nullopt, 1);
  {
    TableReader m(r.table("model"), source, "model");
    read_model(m, task);
  }
  read_sensory(r.array_of_tables("sensory"), source, task);
  read_motor(r.array_of_tables("motor"), source, task);
  if (r.has("shaping")) {
    TableReader s(r.table("shaping"), source, "shaping");
    const auto kind = s.get<std::string>("kind");
    if (kind == "centering_bonus")
      task.shaping.kind = ShapingSpec::Kind::centering_bonus;
    else if (kind != "none")
      throw Error(fmt::format("{}: shaping.kind must be \"none\" or \"centering_bonus\"", source));
    task.shaping.observation = s.get_at_least("observation", 0, 0);
    task.shaping.scale = s.get_or("scale", task.shaping.scale);
  }
  {
    TableReader o(r.table("objective"), source, "objective");
    task.objective.rollouts = o.get_at_least("rollouts", std::nullopt, 1);
    task.objective.filter = o.get_at_least("filter", std::nullopt, 1);
    if (task.objective.filter > task.objective.rollouts)
      throw Error(
          fmt::format("{}: objective.filter (k = {}) cannot exceed objective.rollouts (N = {})",
                      source, task.objective.filter, task.objective.rollouts));
  }
  if (r.has("search")) {
    TableReader s(r.table("search"), source, "search");
    read_search(s, task);
  }
  {
    TableReader s(r.table("success"), source, "success");
    task.success.threshold = s.get<double>("threshold");
    task.success.episodes = s.get_at_least("episodes", task.success.episodes, 1);
    const auto which = s.get_or<std::string>("return", "training");
    if (which == "environment")
      task.success.on_environment_return = true;
    else if (which != "training")
      throw Error(
          fmt::format("{}: success.return must be \"training\" or \"environment\"", source));
    if (s.has("trap")) read_traps(s.array_of_tables("trap"), source, task);
  }
}

// "a.b[2].c=value": sets that key, parsing the value as TOML (or as a string if it is not).
void apply_override(toml::table& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error(fmt::format("--set '{}': expected KEY=VALUE", assignment));
  const auto key_path = assignment.substr(0, eq);
  const auto value_text = assignment.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value_text);
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert("v", value_text);  // a bare word: take it as a string
  }
  const toml::node& value = *parsed.get("v");
  toml::table* table = &root;
  const auto parts = detail::split(key_path, '.');
  for (std::size_t i = 0; i < parts.size(); ++i) {
    std::string_view part = parts[i];
    std::optional<std::size_t> index;
    if (const auto open = part.find('['); open != std::string_view::npos && part.back() == ']') {
      const auto n = detail::parse_integer(part.substr(open + 1, part.size() - open - 2));
      if (!n || *n < 0) throw Error(fmt::format("--set '{}': bad index in '{}'", assignment, part));
      index = static_cast<std::size_t>(*n);
      part = part.substr(0, open);
    }
    const bool last = i + 1 == parts.size();
    if (last && !index) {
      table->insert_or_assign(part, value);
      return;
    }
    toml::node* node = table->get(part);
    if (index) {
      auto* array = node ? node->as_array() : nullptr;
      if (!array || *index >= array->size() || !(*array)[*index].is_table())
        throw Error(
            fmt::format("--set '{}': the task has no table '{}[{}]'", assignment, part, *index));
      table = (*array)[*index].as_table();
      if (last)
        throw Error(
            fmt::format("--set '{}': a key must follow '{}[{}]'", assignment, part, *index));
      continue;
    }
    if (!node) node = table->insert_or_assign(part, toml::table{}).first->second.as_table();
    if (!node->is_table())
      throw Error(fmt::format("--set '{}': '{}' is not a table", assignment, part));
    table = node->as_table();
  }
}

const detail::EmbeddedFile* builtin_task(std::string_view name) {
  for (const auto& file : detail::embedded_files()) {
    const std::string_view p = file.path;
    if (p.starts_with("tasks/") && p.ends_with(".toml") && p.substr(6, p.size() - 11) == name)
      return &file;
  }
  return nullptr;
}

}  // namespace

Task parse_task(std::string_view text, std::string_view source,
                std::span<const std::string> overrides) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw Error(fmt::format("{}:{}: {}", source, e.source().begin.line, e.description()));
  }
  for (const auto& o : overrides) apply_override(root, o);
  Task task;
  task.source = std::string(source);
  read_task(root, task.source, task);
  if (!source.starts_with("tasks/")) {
    // A circuit path in a task file is relative to that file.
    const auto dir = std::filesystem::path(source).parent_path();
    const auto candidate = dir / task.circuit;
    std::error_code ec;
    if (!dir.empty() && std::filesystem::exists(candidate, ec)) task.circuit = candidate.string();
  }
  return task;
}

Task load_task(std::string_view path_or_name, std::span<const std::string> overrides) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(std::filesystem::path(path_or_name), ec))
    return parse_task(read_text_file(std::filesystem::path(path_or_name)), path_or_name, overrides);
  if (const auto* file = builtin_task(path_or_name))
    return parse_task({file->data, file->size}, file->path, overrides);
  std::string known;
  for (const auto& n : builtin_task_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error(
      fmt::format("{}: no such task file or built-in task (built-ins: {})", path_or_name, known));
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

Interface make_interface(const Task& task, const Circuit& circuit, const Environment& env) {
  const auto neuron = [&](const std::string& name) {
    if (auto i = circuit.find(name)) return *i;
    std::string names;
    for (const auto& n : circuit.neurons()) names += (names.empty() ? "" : ", ") + n.name;
    throw Error(
        fmt::format("task {}: the circuit has no neuron '{}' (it has {})", task.name, name, names));
  };
  std::vector<SensoryChannel> sensory;
  for (const auto& s : task.sensory) {
    SensoryChannel c;
    c.observation = s.observation;
    c.transform = s.transform;
    c.positive = neuron(s.positive);
    c.negative = s.negative.empty() ? -1 : neuron(s.negative);
    c.lower = s.lower;
    c.upper = s.upper;
    sensory.push_back(c);
  }
  std::vector<MotorChannel> motor;
  for (const auto& m : task.motor) {
    MotorChannel c{m.action, neuron(m.positive), m.negative.empty() ? -1 : neuron(m.negative),
                   m.lower, m.upper};
    motor.push_back(c);
  }
  try {
    return Interface(std::move(sensory), std::move(motor), task.mapping, env.observation_size(),
                     env.action_size());
  } catch (const Error& e) {
    throw Error(fmt::format("task {}: {}", task.name, e.what()));
  }
}

Circuit load_task_circuit(const Task& task) {
  return load_circuit(task.circuit);
}

const TrapSpec* find_trap(const SuccessSpec& success, double final_mean) {
  for (const auto& trap : success.traps)
    if (std::abs(final_mean - trap.mean) <= trap.tolerance) return &trap;
  return nullptr;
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

std::optional<SearchMethod> search_method_from_string(std::string_view name) {
  for (const auto m : {SearchMethod::paper, SearchMethod::restarts})
    if (to_string(m) == name) return m;
  return std::nullopt;
}

}  // namespace ncp
