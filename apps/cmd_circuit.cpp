#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>

#include "commands.hpp"
#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/generate.hpp"

namespace ncp::cli {
namespace {

// The learned projections, a row a line (docs/task-format.md "Projections").
void show_projection(const Projection& p) {
  for (const auto& [m, what] : {std::pair{&p.input, "input projection (observation x inputs)"},
                                std::pair{&p.output, "output projection (outputs x actions)"}}) {
    if (m->empty()) continue;
    fmt::print("\n  {}: {} x {}\n", what, m->rows, m->cols);
    for (int r = 0; r < m->rows; ++r) {
      fmt::print("  {:>3}", r);
      for (int c = 0; c < m->cols; ++c) fmt::print(" {:>10.4g}", m->at(r, c));
      fmt::print("\n");
    }
  }
}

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
  show_projection(c.projection());
  return 0;
}

int convert(const std::string& in, const std::string& out) {
  const Circuit c = load_circuit(in);
  save_circuit(c, out);
  fmt::print("wrote {} ({} neurons, {} synapses)\n", out, c.size(), c.synapses().size());
  return 0;
}

struct GenerateOptions {
  std::string kind, out;
  std::uint64_t seed = 1;
  std::optional<int> sensory, inter, command, motor;
  std::optional<int> sensory_fanout, inter_fanout, recurrent, motor_fanin, units, synapses;
  std::optional<double> sparsity;
  bool self_connections = false, generic_names = false;
};

// A size or count option, and the kinds it applies to (a flag of another kind is refused,
// rather than silently ignored).
struct CountFlag {
  std::string_view flag;
  std::optional<int> GenerateOptions::*value;
  std::string_view kinds;
  std::string_view help;
};
constexpr std::array<CountFlag, 10> kCountFlags{{
    {"--sensory", &GenerateOptions::sensory, "ncp auto random full",
     "Sensory neurons (a task drives them in pairs: 2 per observation)"},
    {"--inter", &GenerateOptions::inter, "ncp random full", "Inter neurons"},
    {"--command", &GenerateOptions::command, "ncp random full", "Command neurons"},
    {"--motor", &GenerateOptions::motor, "ncp auto random full",
     "Motor neurons (a task reads them in pairs: 2 per action)"},
    {"--sensory-fanout", &GenerateOptions::sensory_fanout, "ncp",
     "Distinct inter targets of each sensory neuron"},
    {"--inter-fanout", &GenerateOptions::inter_fanout, "ncp",
     "Distinct command targets of each inter neuron"},
    {"--recurrent", &GenerateOptions::recurrent, "ncp",
     "Distinct recurrent command -> command synapses"},
    {"--motor-fanin", &GenerateOptions::motor_fanin, "ncp",
     "Distinct command sources of each motor neuron"},
    {"--units", &GenerateOptions::units, "auto",
     "Inter + command + motor neurons (ncps AutoNCP's units)"},
    {"--synapses", &GenerateOptions::synapses, "random", "Synapses of the random circuit"},
}};

bool applies(std::string_view kinds, std::string_view kind) {
  for (std::size_t at = 0; at < kinds.size();) {
    const auto end = std::min(kinds.find(' ', at), kinds.size());
    if (kinds.substr(at, end - at) == kind) return true;
    at = end + 1;
  }
  return false;
}

void refuse_foreign_flags(const GenerateOptions& o) {
  const auto refuse = [&](std::string_view flag, std::string_view kinds) {
    throw Error(fmt::format("{} does not apply to KIND {} (it is for: {})", flag, o.kind, kinds));
  };
  for (const auto& f : kCountFlags)
    if ((o.*f.value).has_value() && !applies(f.kinds, o.kind)) refuse(f.flag, f.kinds);
  if (o.sparsity && o.kind != "auto") refuse("--sparsity", "auto");
  if (o.self_connections && o.kind != "full") refuse("--self-connections", "full");
}

RoleSizes role_sizes(const GenerateOptions& o) {
  const RoleSizes d;
  return {o.sensory.value_or(d.sensory), o.inter.value_or(d.inter), o.command.value_or(d.command),
          o.motor.value_or(d.motor)};
}

Circuit generate(const GenerateOptions& o) {
  refuse_foreign_flags(o);
  const auto naming = o.generic_names ? NeuronNaming::generic : NeuronNaming::tw_when_tw_sized;
  if (o.kind == "ncp") {
    NcpWiringOptions n;
    n.sizes = role_sizes(o);
    n.sensory_fanout = o.sensory_fanout.value_or(n.sensory_fanout);
    n.inter_fanout = o.inter_fanout.value_or(n.inter_fanout);
    n.recurrent_command_synapses = o.recurrent.value_or(n.recurrent_command_synapses);
    n.motor_fanin = o.motor_fanin.value_or(n.motor_fanin);
    n.naming = naming;
    return generate_ncp_wiring(n, o.seed);
  }
  if (o.kind == "auto") {
    AutoNcpOptions a;
    a.units = o.units.value_or(a.units);
    a.motor = o.motor.value_or(a.motor);
    a.sensory = o.sensory.value_or(a.sensory);
    a.sparsity = o.sparsity.value_or(a.sparsity);
    a.naming = naming;
    return generate_auto_ncp(a, o.seed);
  }
  if (o.kind == "random") {
    RandomCircuitOptions r;
    r.sizes = role_sizes(o);
    r.synapses = o.synapses.value_or(r.synapses);
    r.naming = naming;
    return generate_random_circuit(r, o.seed);
  }
  FullCircuitOptions f;
  f.sizes = role_sizes(o);
  f.self_connections = o.self_connections;
  f.naming = naming;
  return generate_full_circuit(f, o.seed);
}

int write_generated(const GenerateOptions& o) {
  const Circuit c = generate(o);
  save_circuit(c, o.out);
  std::array<int, 3> kinds{};  // by SynapseKind
  for (const auto& s : c.synapses()) ++kinds[static_cast<std::size_t>(s.kind)];
  const auto count = [&](Role role) { return c.neurons_with_role(role).size(); };
  fmt::print(
      "wrote {}: {} circuit, {} neurons ({} sensory, {} inter, {} command, {} motor), {} synapses "
      "({} excitatory, {} inhibitory, {} gap junctions)\n",
      o.out, o.kind, c.size(), count(Role::sensory), count(Role::inter), count(Role::command),
      count(Role::motor), c.synapses().size(), kinds[0], kinds[1], kinds[2]);
  return 0;
}

void add_generate_command(CLI::App& command, Action& action) {
  auto o = std::make_shared<GenerateOptions>();
  auto* gen = command.add_subcommand(
      "generate",
      "Generate a circuit: ncp (layered neural circuit policy), auto (ncp sized by ncps' "
      "AutoNCP), random (the original release's random circuits), full (fully connected)");
  gen->add_option("kind", o->kind, "ncp, auto, random or full")
      ->required()
      ->check(CLI::IsMember({"ncp", "auto", "random", "full"}));
  for (const auto& f : kCountFlags)
    gen->add_option(std::string(f.flag), (*o).*f.value,
                    fmt::format("{} (KIND {})", f.help, f.kinds));
  gen->add_option("--sparsity", o->sparsity, "AutoNCP's sparsity, 0.1 to 1 (default 0.5; auto)");
  gen->add_flag("--self-connections", o->self_connections,
                "Also a synapse from each neuron onto itself (full; ncps' default)");
  gen->add_flag("--generic-names", o->generic_names,
                "Name neurons S0.. I0.. C0.. M0.. even at the TW circuit's sizes");
  gen->add_option("--seed", o->seed, "Seed of the random draws (default 1)");
  gen->add_option("--out", o->out, "Output file (.ncp; .bnn for the original format)")->required();
  gen->callback([o, &action] { action = [o] { return write_generated(*o); }; });
}

}  // namespace

void add_circuit_command(CLI::App& app, Action& action) {
  auto* command = app.add_subcommand("circuit", "Inspect, convert and generate circuit files");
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

  add_generate_command(*command, action);
}

}  // namespace ncp::cli
