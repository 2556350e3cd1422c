// The analysis file of `ncp analyze` (docs/viewer.md): read strictly, and matched against the
// circuit it is shown with, so that importance is never drawn on the wrong neurons.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <tuple>
#include <unordered_set>

#include "ncp/error.hpp"
#include "ncp/files.hpp"
#include "report/viewer.hpp"

namespace ncp::report {
namespace {

using nlohmann::json;

const json& member(const json& object, std::string_view where, const char* key) {
  const auto it = object.find(key);
  if (it == object.end()) throw Error(fmt::format("{}'{}' is missing", where, key));
  return *it;
}

double number(const json& object, std::string_view where, const char* key) {
  const auto& v = member(object, where, key);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw Error(fmt::format("{}'{}' must be a finite number, not {}", where, key, v.dump()));
  return v.get<double>();
}

std::string text(const json& object, std::string_view where, const char* key) {
  const auto& v = member(object, where, key);
  if (!v.is_string())
    throw Error(fmt::format("{}'{}' must be a string, not {}", where, key, v.dump()));
  return v.get<std::string>();
}

std::uint64_t integer(const json& object, std::string_view where, const char* key) {
  const auto& v = member(object, where, key);
  // Seeds take all 64 bits: an unsigned value is read as one, a negative one is refused.
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0))
    throw Error(fmt::format("{}'{}' must be a non-negative integer, not {}", where, key, v.dump()));
  return v.get<std::uint64_t>();
}

const json& array(const json& object, std::string_view where, const char* key) {
  const auto& v = member(object, where, key);
  if (!v.is_array()) throw Error(fmt::format("{}'{}' must be a list", where, key));
  return v;
}

SynapseKind kind_of(const std::string& kind, std::string_view where) {
  for (const auto k : {SynapseKind::excitatory, SynapseKind::inhibitory, SynapseKind::gap_junction})
    if (kind == to_string(k)) return k;
  throw Error(fmt::format("{}'kind' must be excitatory, inhibitory or gap_junction, not '{}'",
                          where, kind));
}

int neuron_of(const Circuit& circuit, const std::string& name, std::string_view where) {
  const auto index = circuit.find(name);
  if (!index)
    throw Error(fmt::format("{}the circuit has no neuron '{}': an analysis of another circuit?",
                            where, name));
  return *index;
}

void read_neurons(const json& list, const Circuit& circuit, Analysis& out) {
  std::unordered_set<std::string> seen;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto where = fmt::format("neurons[{}]: ", i);
    if (!list[i].is_object()) throw Error(fmt::format("{}must be an object", where));
    NeuronEffect e{text(list[i], where, "neuron"), number(list[i], where, "mean"),
                   number(list[i], where, "std"), number(list[i], where, "change")};
    neuron_of(circuit, e.neuron, where);
    if (!seen.insert(e.neuron).second)
      throw Error(fmt::format("{}neuron '{}' is listed twice", where, e.neuron));
    out.neurons.push_back(std::move(e));
  }
}

void read_synapses(const json& list, const Circuit& circuit, Analysis& out) {
  std::set<std::tuple<int, int, SynapseKind>> wired, seen;
  for (const auto& s : circuit.synapses()) wired.emplace(s.source, s.target, s.kind);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto where = fmt::format("synapses[{}]: ", i);
    if (!list[i].is_object()) throw Error(fmt::format("{}must be an object", where));
    SynapseEffect e{text(list[i], where, "source"),
                    text(list[i], where, "target"),
                    kind_of(text(list[i], where, "kind"), where),
                    number(list[i], where, "mean"),
                    number(list[i], where, "std"),
                    number(list[i], where, "change")};
    const auto key = std::make_tuple(neuron_of(circuit, e.source, where),
                                     neuron_of(circuit, e.target, where), e.kind);
    if (!wired.contains(key))
      throw Error(
          fmt::format("{}the circuit has no {} synapse {} -> {}: an analysis of another circuit?",
                      where, to_string(e.kind), e.source, e.target));
    if (!seen.insert(key).second)
      throw Error(fmt::format("{}synapse {} -> {} is listed twice", where, e.source, e.target));
    out.synapses.push_back(std::move(e));
  }
}

Analysis analysis_from_json(const json& j, const Circuit& circuit) {
  if (!j.is_object()) throw Error("not a JSON object");
  Analysis out;
  out.task = text(j, "", "task");
  out.circuit = text(j, "", "circuit");
  out.episodes = static_cast<int>(
      std::min<std::uint64_t>(integer(j, "", "episodes"), std::numeric_limits<int>::max()));
  out.seed = integer(j, "", "seed");
  const auto& baseline = member(j, "", "baseline");
  if (!baseline.is_object()) throw Error("'baseline' must be an object {mean, std}");
  out.baseline_mean = number(baseline, "baseline: ", "mean");
  out.baseline_std = number(baseline, "baseline: ", "std");
  read_neurons(array(j, "", "neurons"), circuit, out);
  read_synapses(array(j, "", "synapses"), circuit, out);
  return out;
}

}  // namespace

Analysis parse_analysis(std::string_view text, std::string_view source, const Circuit& circuit) {
  try {
    return analysis_from_json(json::parse(text), circuit);
  } catch (const json::exception& e) {
    throw Error(fmt::format("{}: not an analysis file of `ncp analyze`: {}", source, e.what()));
  } catch (const Error& e) {
    throw Error(fmt::format("{}: not an analysis file of `ncp analyze`: {}", source, e.what()));
  }
}

Analysis read_analysis(const fs::path& path, const Circuit& circuit) {
  return parse_analysis(read_text_file(path), path.string(), circuit);
}

json importance_data(const Analysis& analysis, const Circuit& circuit) {
  const auto scale = [](const auto& effects) {
    double largest = 0;
    for (const auto& e : effects) largest = std::max(largest, std::abs(e.change));
    return largest > 0 ? 1 / largest : 0.0;
  };
  json neurons(circuit.size(), nullptr), synapses(circuit.synapses().size(), nullptr);
  const double neuron_scale = scale(analysis.neurons), synapse_scale = scale(analysis.synapses);
  for (const auto& e : analysis.neurons)
    neurons[*circuit.find(e.neuron)] = {{"importance", std::abs(e.change) * neuron_scale},
                                        {"change", e.change},
                                        {"mean", e.mean},
                                        {"std", e.std}};
  const auto& all = circuit.synapses();
  for (const auto& e : analysis.synapses) {
    const int source = *circuit.find(e.source), target = *circuit.find(e.target);
    const auto it = std::find_if(all.begin(), all.end(), [&](const Synapse& s) {
      return s.source == source && s.target == target && s.kind == e.kind;
    });
    synapses[it - all.begin()] = {{"importance", std::abs(e.change) * synapse_scale},
                                  {"change", e.change},
                                  {"mean", e.mean},
                                  {"std", e.std}};
  }
  return {{"task", analysis.task},
          {"circuit", analysis.circuit},
          {"episodes", analysis.episodes},
          {"seed", analysis.seed},
          {"baseline", {{"mean", analysis.baseline_mean}, {"std", analysis.baseline_std}}},
          {"neurons", std::move(neurons)},
          {"synapses", std::move(synapses)}};
}

}  // namespace ncp::report
