// `ncp analyze`: which neurons and synapses a circuit policy needs (docs/analysis.md).
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <numeric>

#include "commands.hpp"
#include "ncp/ablation.hpp"
#include "ncp/error.hpp"
#include "ncp/files.hpp"

namespace ncp::cli {
namespace {

namespace fs = std::filesystem;

struct AnalyzeOptions {
  TaskOptions task;
  int episodes = 0;  // 0: the task's success.episodes, at most 20 (1 for deterministic parking)
  std::uint64_t seed = 1;
  int top = 10;
  std::string out = "analysis";
  ThreadOption threads;
};

// Indices of `effects`, largest |change| first.
std::vector<std::size_t> by_magnitude(const std::vector<AblationEffect>& effects) {
  std::vector<std::size_t> order(effects.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(effects[a].change) > std::abs(effects[b].change);
  });
  return order;
}

void print_effects(const std::vector<AblationEffect>& effects, std::size_t limit,
                   const std::function<std::string(int)>& label) {
  const auto order = by_magnitude(effects);
  for (std::size_t i = 0; i < std::min(limit, order.size()); ++i) {
    const auto& e = effects[order[i]];
    fmt::print("  {:<34} {:>+12.4f}   ({:.4f} +- {:.4f})\n", label(e.index), e.change,
               e.returns.mean, e.returns.std);
  }
}

std::string sensitivity_csv(const Circuit& circuit, const Sensitivity& s) {
  std::string csv = "step";
  for (int a = 0; a < s.actions; ++a)
    for (const auto& n : circuit.neurons()) csv += fmt::format(",a{}/{}", a, n.name);
  csv += "\n";
  for (int t = 0; t < s.steps; ++t) {
    csv += std::to_string(t + 2);  // the action of step t + 2 against the potentials after t + 1
    for (int a = 0; a < s.actions; ++a)
      for (int n = 0; n < s.neurons; ++n) csv += fmt::format(",{}", s.at(t, a, n));
    csv += "\n";
  }
  return csv;
}

void print_sensitivity(const Circuit& circuit, const Sensitivity& s) {
  for (int a = 0; a < s.actions; ++a) {
    std::vector<std::pair<double, std::string>> ranked;
    for (int n = 0; n < s.neurons; ++n)
      ranked.emplace_back(s.mean_magnitude[static_cast<std::size_t>(a) * s.neurons + n],
                          circuit.neurons()[static_cast<std::size_t>(n)].name);
    std::stable_sort(ranked.begin(), ranked.end(),
                     [](const auto& x, const auto& y) { return x.first > y.first; });
    std::string line;
    for (std::size_t i = 0; i < std::min<std::size_t>(5, ranked.size()); ++i)
      line += fmt::format("  {} {:.3g}", ranked[i].second, ranked[i].first);
    fmt::print("  action {}:{}\n", a, line);
  }
}

int analyze(const AnalyzeOptions& o) {
  const auto limit = o.threads.apply();
  const Task task = o.task.load_task();
  const Circuit circuit = o.task.load_circuit(task);
  const int episodes = o.episodes > 0 ? o.episodes : std::clamp(task.success.episodes, 1, 20);
  const Ablation ablation = ablate(task, circuit, episodes, o.seed);
  const Sensitivity sensitivity = action_sensitivity(task, circuit, o.seed);
  const fs::path out(o.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec)
    throw Error(fmt::format("--out {}: cannot create the directory: {}", o.out, ec.message()));
  const std::string name = o.task.circuit.empty() ? task.circuit : o.task.circuit;
  write_text_file_atomically(out / "ablation.json",
                             ablation_json(task, circuit, name, ablation, sensitivity, o.seed));
  write_text_file_atomically(out / "sensitivity.csv", sensitivity_csv(circuit, sensitivity));
  fmt::print(
      "{}, circuit {}: {} episode{} (seed {}), {} return of the intact circuit {:.4f} +- "
      "{:.4f}\n",
      task.name, name, episodes, episodes == 1 ? "" : "s", o.seed,
      ablation.environment_return ? "environment" : "training", ablation.intact.mean,
      ablation.intact.std);
  fmt::print("each neuron silenced (held at its leak potential), largest change first:\n");
  print_effects(ablation.neurons, ablation.neurons.size(),
                [&](int i) { return circuit.neurons()[static_cast<std::size_t>(i)].name; });
  fmt::print("each synapse removed, the {} largest changes:\n", o.top);
  print_effects(ablation.synapses, static_cast<std::size_t>(o.top),
                [&](int i) { return synapse_label(circuit, i); });
  fmt::print("mean |d action / d potential| (per mV) along episode {}, the largest:\n", o.seed);
  print_sensitivity(circuit, sensitivity);
  const auto tools = report::Tools::find();
  if (tools.gnuplot.empty()) {
    fmt::print(
        "wrote {0}/ablation.json, {0}/sensitivity.csv (no figure: gnuplot is not "
        "installed)\n",
        out.string());
    return 0;
  }
  const auto figure = report::plot_ablation(tools, circuit, ablation, out / "importance");
  fmt::print("wrote {0}/ablation.json, {0}/sensitivity.csv, {1}\n", out.string(),
             figure.png.string());
  return 0;
}

}  // namespace

void add_analyze_command(CLI::App& app, Action& action) {
  auto options = std::make_shared<AnalyzeOptions>();
  auto* command = app.add_subcommand(
      "analyze", "Which neurons and synapses matter: the return with each silenced or removed");
  options->task.add_to(*command);
  command
      ->add_option("--episodes", options->episodes,
                   "Episodes per variant, the same seeds for every one (default: the task's "
                   "success.episodes, at most 20)")
      ->check(CLI::Range(1, 100000));
  command->add_option("--seed", options->seed, "Seed of the episode seeds (default 1)");
  command->add_option("--top", options->top, "Synapses to list (default 10)")
      ->check(CLI::Range(0, 100000));
  command->add_option("--out", options->out,
                      "Directory for ablation.json, sensitivity.csv and the figure (default "
                      "analysis)");
  options->threads.add_to(*command);
  command->callback([options, &action] { action = [options] { return analyze(*options); }; });
}

}  // namespace ncp::cli
