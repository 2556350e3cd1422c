// What the figures show, computed from traces, circuits and run directories.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/report.hpp"
#include "util/text.hpp"

namespace ncp::report {
namespace {

// For each neuron of the circuit, its column among the trace's potentials.
std::vector<int> neuron_columns(const Trace& trace, const Circuit& circuit) {
  std::vector<int> columns;
  for (const auto& n : circuit.neurons()) {
    const auto it = std::find(trace.neuron_names.begin(), trace.neuron_names.end(), n.name);
    if (it == trace.neuron_names.end())
      throw Error(
          fmt::format("the trace has no column for neuron '{}' of the circuit: was it "
                      "recorded with another circuit?",
                      n.name));
    columns.push_back(static_cast<int>(it - trace.neuron_names.begin()));
  }
  return columns;
}

double normalise(double v, double vleak, double lowest, double highest) {
  if (v >= vleak) return highest > vleak ? (v - vleak) / (highest - vleak) : 0.0;
  return vleak > lowest ? (v - vleak) / (vleak - lowest) : 0.0;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// Iteration -> evaluation of one agent's curve.csv.
std::map<int, double> read_curve(const fs::path& file) {
  const auto text = read_text_file(file);
  std::map<int, double> points;
  int line_number = 0;
  for (const auto line : detail::split_lines(text)) {
    ++line_number;
    if (line_number == 1 || detail::trim(line).empty()) continue;  // header
    const auto fields = detail::split(line, ',');
    if (fields.size() < 3)
      throw Error(fmt::format("{}:{}: expected iteration,objective,evaluation,...", file.string(),
                              line_number));
    const auto iteration = detail::parse_integer(detail::trim(fields[0]));
    const auto evaluation = detail::parse_double(detail::trim(fields[2]));
    if (!iteration)
      throw Error(
          fmt::format("{}:{}: not an iteration: '{}'", file.string(), line_number, fields[0]));
    if (evaluation) points[static_cast<int>(*iteration)] = *evaluation;
  }
  return points;
}

}  // namespace

std::vector<std::vector<double>> normalised_potentials(const Trace& trace, const Circuit& circuit) {
  const auto columns = neuron_columns(trace, circuit);
  const auto& neurons = circuit.neurons();
  std::vector<double> lowest(neurons.size(), INFINITY), highest(neurons.size(), -INFINITY);
  for (const auto& row : trace.potentials)
    for (std::size_t i = 0; i < neurons.size(); ++i) {
      lowest[i] = std::min(lowest[i], row[columns[i]]);
      highest[i] = std::max(highest[i], row[columns[i]]);
    }
  std::vector<std::vector<double>> out;
  out.reserve(trace.potentials.size());
  for (const auto& row : trace.potentials) {
    std::vector<double> values(neurons.size());
    for (std::size_t i = 0; i < neurons.size(); ++i)
      values[i] = normalise(row[columns[i]], neurons[i].vleak, lowest[i], highest[i]);
    out.push_back(std::move(values));
  }
  return out;
}

std::vector<std::vector<double>> total_conductances(const Trace& trace, const Circuit& circuit,
                                                    GapJunctionMode gap_junctions) {
  const auto columns = neuron_columns(trace, circuit);
  const auto& neurons = circuit.neurons();
  const std::size_t n = neurons.size();
  std::vector<std::vector<double>> out;
  out.reserve(trace.potentials.size());
  for (const auto& row : trace.potentials) {
    std::vector<double> conductance(n);
    for (std::size_t i = 0; i < n; ++i) conductance[i] = neurons[i].gleak;
    for (const auto& s : circuit.synapses()) {
      if (s.is_chemical()) {
        const double pre = row[columns[s.source]];
        conductance[s.target] += s.weight / (1.0 + std::exp(-s.sigma * (pre - kSynapseMu)));
      } else {
        conductance[s.target] += s.weight;
        if (gap_junctions == GapJunctionMode::bidirectional) conductance[s.source] += s.weight;
      }
    }
    out.push_back(std::move(conductance));
  }
  return out;
}

std::vector<std::vector<double>> synapse_currents(const Trace& trace, const Circuit& circuit) {
  const auto columns = neuron_columns(trace, circuit);
  std::vector<std::vector<double>> out;
  out.reserve(trace.potentials.size());
  for (const auto& row : trace.potentials) {
    std::vector<double> currents;
    currents.reserve(circuit.synapses().size());
    for (const auto& s : circuit.synapses()) {
      const double pre = row[columns[s.source]], post = row[columns[s.target]];
      currents.push_back(s.is_chemical()
                             ? s.weight / (1.0 + std::exp(-s.sigma * (pre - kSynapseMu))) *
                                   (s.reversal() - post)
                             : s.weight * (pre - post));
    }
    out.push_back(std::move(currents));
  }
  return out;
}

std::vector<TimeConstantRange> time_constants(const Trace& trace, const Circuit& circuit,
                                              GapJunctionMode gap_junctions) {
  if (trace.potentials.empty()) throw Error("time constants need a trace with at least one step");
  const auto& neurons = circuit.neurons();
  const std::size_t n = neurons.size();
  std::vector<TimeConstantRange> out(n, {INFINITY, -INFINITY, INFINITY, -INFINITY});
  for (const auto& conductance : total_conductances(trace, circuit, gap_junctions)) {
    for (std::size_t i = 0; i < n; ++i) {
      auto& r = out[i];
      r.conductance_min = std::min(r.conductance_min, conductance[i]);
      r.conductance_max = std::max(r.conductance_max, conductance[i]);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    auto& r = out[i];
    r.tau_min = neurons[i].cm / r.conductance_max;  // more conductance: faster
    r.tau_max = neurons[i].cm / r.conductance_min;
  }
  return out;
}

EnsembleCurve read_ensemble_curve(const fs::path& run_dir) {
  std::vector<std::map<int, double>> agents;
  for (int a = 0;; ++a) {
    const auto file = run_dir / fmt::format("agent-{:02}", a) / "curve.csv";
    std::error_code ec;
    if (!fs::exists(file, ec)) break;
    agents.push_back(read_curve(file));
  }
  if (agents.empty())
    throw Error(fmt::format("{}: no agent-00/curve.csv: not a run directory of `ncp train`",
                            run_dir.string()));
  std::map<int, int> all_iterations;
  for (const auto& a : agents)
    for (const auto& [iteration, value] : a) all_iterations[iteration] = 0;
  EnsembleCurve curve;
  curve.per_agent.resize(agents.size());
  for (const auto& [iteration, unused] : all_iterations) {
    std::vector<double> values;
    for (std::size_t a = 0; a < agents.size(); ++a) {
      const auto it = agents[a].find(iteration);
      const double v = it == agents[a].end() ? std::nan("") : it->second;
      curve.per_agent[a].push_back(v);
      if (!std::isnan(v)) values.push_back(v);
    }
    curve.iterations.push_back(iteration);
    curve.median.push_back(median(values));
    curve.min.push_back(*std::min_element(values.begin(), values.end()));
    curve.max.push_back(*std::max_element(values.begin(), values.end()));
  }
  return curve;
}

}  // namespace ncp::report
