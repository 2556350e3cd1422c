// Writing and reading episode traces (the CSV format of `ncp trace`); recording one is
// trace_record.cpp.
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <unordered_set>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/report.hpp"
#include "util/text.hpp"

namespace ncp::report {
namespace {

bool starts_with_number(std::string_view name, std::string_view prefix) {
  if (name.size() <= prefix.size() || name.substr(0, prefix.size()) != prefix) return false;
  return detail::parse_integer(name.substr(prefix.size())).has_value();
}

// Fills the layout of `trace` from the header line; returns the number of columns.
std::size_t read_header(std::string_view line, const std::string& where, Trace& trace) {
  const auto fields = detail::split(line, ',');
  std::size_t i = 0;
  const auto expect = [&](std::string_view name) {
    if (i >= fields.size() || detail::trim(fields[i]) != name)
      throw Error(
          fmt::format("{}:1: not an episode trace (expected column '{}' at position {}; "
                      "write traces with `ncp trace --out FILE`)",
                      where, name, i + 1));
    ++i;
  };
  expect("step");
  while (i < fields.size() && starts_with_number(detail::trim(fields[i]), "obs")) {
    ++trace.observation_size;
    ++i;
  }
  while (i < fields.size() && starts_with_number(detail::trim(fields[i]), "action")) {
    ++trace.action_size;
    ++i;
  }
  expect("reward");
  expect("training_reward");
  std::unordered_set<std::string_view> seen;
  for (; i < fields.size(); ++i) {
    const auto name = detail::trim(fields[i]);
    if (auto problem = neuron_name_problem(name); !problem.empty())
      throw Error(fmt::format("{}:1: column {}: {}", where, i + 1, problem));
    if (!seen.insert(name).second)
      throw Error(fmt::format("{}:1: column {}: neuron '{}' appears twice", where, i + 1, name));
    trace.neuron_names.emplace_back(name);
  }
  if (trace.observation_size == 0 || trace.action_size == 0 || trace.neuron_names.empty())
    throw Error(fmt::format("{}:1: a trace needs obs, action and neuron columns", where));
  return fields.size();
}

}  // namespace

std::string format_trace(const Trace& trace) {
  std::string out = "step";
  for (int i = 0; i < trace.observation_size; ++i) out += fmt::format(",obs{}", i);
  for (int i = 0; i < trace.action_size; ++i) out += fmt::format(",action{}", i);
  out += ",reward,training_reward";
  for (const auto& name : trace.neuron_names) out += fmt::format(",{}", name);
  out += '\n';
  for (int t = 0; t < trace.size(); ++t) {
    out += fmt::format("{}", trace.steps[t]);
    for (double v : trace.observations[t]) out += fmt::format(",{}", v);
    for (double v : trace.actions[t]) out += fmt::format(",{}", v);
    out += fmt::format(",{},{}", trace.rewards[t], trace.training_rewards[t]);
    for (double v : trace.potentials[t]) out += fmt::format(",{}", v);
    out += '\n';
  }
  return out;
}

void write_trace(const Trace& trace, const fs::path& path) {
  write_text_file_atomically(path, format_trace(trace));
}

Trace read_trace(const fs::path& path) {
  return parse_trace(read_text_file(path), path.string());
}

Trace parse_trace(std::string_view text, std::string_view source) {
  const std::string where(source);
  Trace trace;
  std::size_t columns = 0;
  int line_number = 0;
  for (const auto line : detail::split_lines(text)) {
    ++line_number;
    if (detail::trim(line).empty()) continue;
    if (columns == 0) {
      columns = read_header(line, where, trace);
      continue;
    }
    const auto fields = detail::split(line, ',');
    if (fields.size() != columns)
      throw Error(fmt::format("{}:{}: expected {} values, got {}", where, line_number, columns,
                              fields.size()));
    std::vector<double> row;
    for (const auto field : fields) {
      const auto v = detail::parse_double(detail::trim(field));
      if (!v) throw Error(fmt::format("{}:{}: not a number: '{}'", where, line_number, field));
      row.push_back(*v);
    }
    const auto obs = row.begin() + 1;
    const auto act = obs + trace.observation_size;
    const auto rew = act + trace.action_size;
    // Checked as a double: a value outside int's range must never reach the conversion.
    constexpr int kMaxStep = std::numeric_limits<int>::max();
    if (!(row[0] >= 0 && row[0] <= kMaxStep && row[0] == std::floor(row[0])))
      throw Error(fmt::format("{}:{}: step '{}' must be an integer in 0..{}", where, line_number,
                              detail::trim(fields[0]), kMaxStep));
    trace.steps.push_back(static_cast<int>(row[0]));
    trace.observations.emplace_back(obs, act);
    trace.actions.emplace_back(act, rew);
    trace.rewards.push_back(rew[0]);
    trace.training_rewards.push_back(rew[1]);
    trace.potentials.emplace_back(rew + 2, row.end());
  }
  if (columns == 0 || trace.steps.empty())
    throw Error(fmt::format("{}: an episode trace needs a header and at least one step", where));
  return trace;
}

}  // namespace ncp::report
