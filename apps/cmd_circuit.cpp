#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "ncp/circuit_io.hpp"

namespace ncp::cli {
namespace {

int show(const std::string& path) {
  const Circuit c = load_circuit(path);
  fmt::print("circuit {}: {} neurons, {} synapses, {} parameters\n", c.name.empty() ? path : c.name,
             c.size(), c.synapses().size(), c.parameter_count());
  fmt::print("\n  {:<3} {:<8} {:<8} {:>10} {:>10} {:>10} {:>9}\n", "#", "neuron", "role", "C_m",
             "G_leak", "V_leak", "tau (s)");
  for (int i = 0; i < c.size(); ++i) {
    const auto& n = c.neurons()[i];
    fmt::print("  {:<3} {:<8} {:<8} {:>10.6g} {:>10.6g} {:>10.6g} {:>9.4g}{}\n", i, n.name,
               to_string(n.role), n.cm, n.gleak, n.vleak, n.cm / n.gleak,
               n.held_potential ? fmt::format("  held at {} mV", *n.held_potential) : "");
  }
  fmt::print("\n  {:<8} {:<8} {:<12} {:>10} {:>8}\n", "from", "to", "type", "w", "sigma");
  for (const auto& s : c.synapses()) {
    fmt::print("  {:<8} {:<8} {:<12} {:>10.6g} {:>8}\n", c.neurons()[s.source].name,
               c.neurons()[s.target].name, to_string(s.kind), s.weight,
               s.is_chemical() ? fmt::format("{:.6g}", s.sigma) : "-");
  }
  return 0;
}

int convert(const std::string& in, const std::string& out) {
  const Circuit c = load_circuit(in);
  save_circuit(c, out);
  fmt::print("wrote {} ({} neurons, {} synapses)\n", out, c.size(), c.synapses().size());
  return 0;
}

}  // namespace

void add_circuit_command(CLI::App& app, Action& action) {
  auto* command = app.add_subcommand("circuit", "Inspect and convert circuit files");
  command->require_subcommand(1);
  auto path = std::make_shared<std::string>();
  auto* show_cmd = command->add_subcommand("show", "Print a circuit's neurons and synapses");
  show_cmd->add_option("file", *path, "Circuit file (.ncp or .bnn) or built-in name")->required();
  show_cmd->callback([path, &action] { action = [path] { return show(*path); }; });

  auto paths = std::make_shared<std::pair<std::string, std::string>>();
  auto* convert_cmd = command->add_subcommand(
      "convert", "Convert between the ncp format and the original .bnn (by file extension)");
  convert_cmd->add_option("in", paths->first, "Input circuit")->required();
  convert_cmd->add_option("out", paths->second, "Output file (.bnn for the original format)")
      ->required();
  convert_cmd->callback(
      [paths, &action] { action = [paths] { return convert(paths->first, paths->second); }; });
}

}  // namespace ncp::cli
