// Recording, writing and reading episode traces (the CSV format of `ncp trace`).
#include <fmt/format.h>

#include <cmath>
#include <limits>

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
  for (; i < fields.size(); ++i) trace.neuron_names.emplace_back(detail::trim(fields[i]));
  if (trace.observation_size == 0 || trace.action_size == 0 || trace.neuron_names.empty())
    throw Error(fmt::format("{}:1: a trace needs obs, action and neuron columns", where));
  return fields.size();
}

}  // namespace

Trace record_trace(const Task& task, const Circuit& circuit, std::uint64_t seed,
                   EpisodeResult* result) {
  const Evaluator evaluator(task, circuit);
  Trace trace;
  trace.observation_size = evaluator.interface().observation_size();
  trace.action_size = evaluator.interface().action_size();
  for (const auto& n : circuit.neurons()) trace.neuron_names.push_back(n.name);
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

void write_trace(const Trace& trace, const fs::path& path) {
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
  write_text_file_atomically(path, out);
}

Trace read_trace(const fs::path& path) {
  const auto text = read_text_file(path);
  const std::string where = path.string();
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
