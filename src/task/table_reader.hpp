#pragma once
// The strict reader of a task file's TOML tables (task.cpp): every key read or refused, every
// number in its range, every error naming the file and line or the `--set` option.
#include <fmt/format.h>

#include <toml++/toml.h>
#include <cmath>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>

#include "ncp/error.hpp"

namespace ncp::task_file {

// The nodes `--set KEY=VALUE` put into the document, by the "--set KEY" that put them there:
// an error in such a value names the option, not the task file (which does not hold it).
using OverrideSources = std::unordered_map<const toml::node*, std::string>;

// Where the values being read came from: the file, and the `--set` options that replaced some
// of its nodes (an error about such a node names the option, not the file).
struct Origin {
  std::string file;
  const OverrideSources* overrides = nullptr;
};

// Limits of the task's numbers (docs/task-format.md "Ranges"): wide enough for every sensible
// task, narrow enough that no value overflows or makes a run hang.
constexpr double kMaxDt = 1.0;                 // seconds per solver step
constexpr double kMaxPotential = 1e4;          // mV, as kHeldPotentialBounds
constexpr double kMaxMappingBound = 1e9;       // |observation or action| mapped to a neuron
constexpr double kMaxShapingScale = 1e6;       // |shaping.scale|
constexpr double kMaxReturn = 1e12;            // |success.threshold|, trap mean and tolerance
constexpr double kMaxSearchStd = 1e3;          // perturbation and symmetry-breaking stds
constexpr double kMaxStepScale = 1e3;          // search.step_scale_max
constexpr double kMaxPatienceGrowth = 1e3;     // search.restart_patience_growth
constexpr int kMaxHorizon = 10'000'000;        // environment steps per episode
constexpr int kMaxIndex = 1'000'000;           // observation and action indices
constexpr int kMaxEpisodes = 1'000'000;        // rollouts, eval_episodes, success.episodes
constexpr int kMaxAgents = 10'000;             // search.agents
constexpr int kMaxIterations = 1'000'000'000;  // iterations, stall_limit, intervals
constexpr int kMaxCount = 100'000;             // perturbation counts per kind

// Reads one TOML table strictly: required keys must exist, every error names the file, line
// and dotted key, and `refuse_unread_keys` (read_table calls it) refuses what was not read.
class TableReader {
 public:
  TableReader(const toml::table& table, const Origin& origin, std::string prefix)
      : table_(table), origin_(origin), prefix_(std::move(prefix)) {}

  void refuse_unread_keys() const {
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
  // A number in [lowest, highest] (above `lowest` when `above`); required when `fallback` is
  // empty.
  double get_number(std::string_view key, std::optional<double> fallback, double lowest,
                    double highest, bool above = false) {
    const double v = fallback ? get_or(key, *fallback) : get<double>(key);
    if (above && !(v > lowest))
      fail(node_or_table(key), fmt::format("'{}' must be above {}, got {}", path(key), lowest, v));
    if (v < lowest || v > highest)
      fail(node_or_table(key),
           fmt::format("'{}' must be between {} and {}, got {}", path(key), lowest, highest, v));
    return v;
  }
  // An integer in [minimum, maximum]; required when `fallback` is empty.
  int get_at_least(std::string_view key, std::optional<int> fallback, int minimum,
                   int maximum = kMaxIterations) {
    const int v = fallback ? get_or(key, *fallback) : get<int>(key);
    if (v < minimum)
      fail(node_or_table(key),
           fmt::format("'{}' must be at least {}, got {}", path(key), minimum, v));
    if (v > maximum)
      fail(node_or_table(key),
           fmt::format("'{}' must be at most {}, got {}", path(key), maximum, v));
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
  // `key = []`: an optional array of tables given empty (a task removing its base's entries).
  bool empty_array(std::string_view key) {
    const auto* node = table_.get(key);
    if (!node || !node->is_array() || !node->as_array()->empty()) return false;
    used_.insert(std::string(key));
    return true;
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
  const Origin& origin() const { return origin_; }
  [[noreturn]] void fail(const toml::node& node, const std::string& message) const {
    if (const auto* sources = origin_.overrides) {
      if (const auto it = sources->find(&node); it != sources->end())
        throw Error(fmt::format("{}: {}", it->second, message));
    }
    // A node from a base task names the base's file (task.cpp, `base`).
    const auto& file = node.source().path ? *node.source().path : origin_.file;
    const auto line = node.source().begin.line;
    if (line > 0) throw Error(fmt::format("{}:{}: {}", file, line, message));
    throw Error(fmt::format("{}: {}", file, message));
  }
  // An error about several keys together: names the `--set` that gave one of them, else the
  // line of the first one the task's own file gave (not a base), else of the first one there
  // is, else the table.
  [[noreturn]] void fail_on(std::initializer_list<std::string_view> keys,
                            const std::string& message) const {
    if (const auto* sources = origin_.overrides)
      for (const auto key : keys)
        if (const auto* node = table_.get(key); node && sources->contains(node))
          fail(*node, message);
    for (const auto key : keys)
      if (const auto* node = table_.get(key);
          node && node->source().path && *node->source().path == origin_.file)
        fail(*node, message);
    for (const auto key : keys)
      if (const auto* node = table_.get(key)) fail(*node, message);
    fail(table_, message);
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
  const Origin& origin_;
  std::string prefix_;
  std::set<std::string> used_;
};

// Reads `table` with `body(reader)`, then refuses every key the body did not read.
template <typename Body>
void read_table(const toml::table& table, const Origin& origin, std::string prefix, Body&& body) {
  TableReader reader(table, origin, std::move(prefix));
  body(reader);
  reader.refuse_unread_keys();
}

// Reads each [[KEY]] table of `r` with `body(reader)`; their errors name KEY[i].
template <typename Body>
void read_each(TableReader& r, std::string_view key, Body&& body) {
  const auto& entries = r.array_of_tables(key);
  for (std::size_t i = 0; i < entries.size(); ++i)
    read_table(*entries[i].as_table(), r.origin(), fmt::format("{}[{}]", r.path(key), i), body);
}

}  // namespace ncp::task_file
