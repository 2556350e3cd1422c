// `ncp analyze`'s outputs: the JSON document and the figure of the ablations.
#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "ncp/ablation.hpp"
#include "ncp/files.hpp"
#include "report/tools.hpp"

namespace ncp {
namespace {

using nlohmann::json;

json stats_json(const ReturnStats& s) {
  return {{"mean", s.mean}, {"std", s.std}, {"min", s.min}, {"max", s.max}};
}

json effect_json(const AblationEffect& e) {
  return {{"mean", e.returns.mean}, {"std", e.returns.std}, {"change", e.change}};
}

}  // namespace

std::string ablation_json(const Task& task, const Circuit& circuit, std::string_view circuit_name,
                          const Ablation& ablation, const Sensitivity& sensitivity,
                          std::uint64_t sensitivity_seed) {
  const auto& neurons = circuit.neurons();
  json j = {{"task", task.name},
            {"circuit", circuit_name},
            {"episodes", ablation.episodes},
            {"seed", ablation.seed},
            {"return", ablation.environment_return ? "environment" : "training"},
            {"baseline", stats_json(ablation.intact)}};
  j["neurons"] = json::array();
  for (const auto& e : ablation.neurons) {
    auto entry = effect_json(e);
    entry["neuron"] = neurons[static_cast<std::size_t>(e.index)].name;
    j["neurons"].push_back(entry);
  }
  j["synapses"] = json::array();
  for (const auto& e : ablation.synapses) {
    const auto& s = circuit.synapses()[static_cast<std::size_t>(e.index)];
    auto entry = effect_json(e);
    entry["source"] = neurons[static_cast<std::size_t>(s.source)].name;
    entry["target"] = neurons[static_cast<std::size_t>(s.target)].name;
    entry["kind"] = to_string(s.kind);
    j["synapses"].push_back(entry);
  }
  json actions = json::array();
  for (int a = 0; a < sensitivity.actions; ++a) {
    json per_neuron = json::object();
    for (int n = 0; n < sensitivity.neurons; ++n)
      per_neuron[neurons[static_cast<std::size_t>(n)].name] =
          sensitivity.mean_magnitude[static_cast<std::size_t>(a) * sensitivity.neurons + n];
    actions.push_back({{"action", a}, {"mean_magnitude", per_neuron}});
  }
  j["sensitivity"] = {{"seed", sensitivity_seed},
                      {"steps", sensitivity.steps},
                      {"unit", "action per mV"},
                      {"actions", actions}};
  return j.dump(2) + "\n";
}

namespace report {
namespace {

// label,change rows for gnuplot (neuron names hold no commas: circuit.hpp).
std::string bars_csv(const std::vector<std::pair<std::string, double>>& bars) {
  std::string csv = "label,change\n";
  for (const auto& [label, change] : bars) csv += fmt::format("{},{}\n", label, change);
  return csv;
}

std::vector<std::pair<std::string, double>> sorted_bars(
    std::vector<std::pair<std::string, double>> bars) {
  std::stable_sort(bars.begin(), bars.end(), [](const auto& a, const auto& b) {
    return std::abs(a.second) > std::abs(b.second);
  });
  return bars;
}

// "#d62728" as the integer gnuplot's `lc rgb variable` takes.
long rgb(std::string_view hex) {
  return std::stol(std::string(hex.substr(1)), nullptr, 16);
}

std::string panel(std::string_view title, const std::string& data) {
  return fmt::format(
      "set title {}\nset style fill solid 0.8 border -1\nset boxwidth 0.7\nset grid ytics\n"
      "set xtics rotate by 60 right\nset ylabel 'change of the mean return'\nunset key\n"
      "plot {} skip 1 using 0:2:($2 < 0 ? {} : {}):xtic(1) with boxes lc rgb variable\n",
      gnuplot_text(title), gnuplot_string(data), rgb(kInhibitoryColour), rgb(kExcitatoryColour));
}

}  // namespace

Figure plot_ablation(const Tools& tools, const Circuit& circuit, const Ablation& ablation,
                     const fs::path& stem) {
  std::vector<std::pair<std::string, double>> neurons, synapses;
  for (const auto& e : ablation.neurons)
    neurons.emplace_back(circuit.neurons()[static_cast<std::size_t>(e.index)].name, e.change);
  for (const auto& e : ablation.synapses)
    synapses.emplace_back(synapse_label(circuit, e.index), e.change);
  const auto neuron_csv = fs::path(stem).concat("-neurons.csv");
  const auto synapse_csv = fs::path(stem).concat("-synapses.csv");
  write_text_file_atomically(neuron_csv, bars_csv(sorted_bars(neurons)));
  write_text_file_atomically(synapse_csv, bars_csv(sorted_bars(synapses)));
  const std::string body = "reset\nset datafile separator ','\nset multiplot layout 2,1\n" +
                           panel(fmt::format("each neuron silenced (intact: {:.4g} +- {:.3g})",
                                             ablation.intact.mean, ablation.intact.std),
                                 neuron_csv.filename()) +
                           panel("each synapse removed", synapse_csv.filename()) +
                           "unset multiplot\n";
  return draw_figure(tools, stem, body, 1000, 800);
}

}  // namespace report
}  // namespace ncp
