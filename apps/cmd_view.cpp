// `ncp view`: one episode as a self-contained HTML page (docs/viewer.md).
#include <fmt/format.h>

#include <memory>
#include <optional>

#include "commands.hpp"
#include "ncp/error.hpp"
#include "ncp/report.hpp"

namespace ncp::cli {
namespace {

namespace fs = std::filesystem;

struct ViewOptions {
  TaskOptions task;
  std::uint64_t seed = 1;
  std::string trace, analysis, out = "view.html";
};

int view(const ViewOptions& o) {
  const Task task = o.task.load_task();
  const Trainable policy = o.task.load_policy(task);
  if (policy.is_network() && !o.analysis.empty())
    throw Error("--analysis colours a circuit by importance; " + o.task.circuit +
                " is a network policy (ncp analyze reads circuits only)");
  report::Trace trace;
  std::string source;
  if (!o.trace.empty()) {
    trace = report::read_trace(o.trace);
    report::check_trace_matches(trace, task, policy, o.trace);
    source = fs::path(o.trace).filename().string();
  } else {
    trace = report::record_trace(task, policy, o.seed);
    source = fmt::format("seed {}", o.seed);
  }
  std::optional<report::Analysis> analysis;
  if (!o.analysis.empty()) analysis = report::read_analysis(o.analysis, policy.circuit());
  const std::string policy_name = o.task.circuit.empty() ? task.circuit : o.task.circuit;
  const auto title =
      fmt::format("{}: {} {}, {}", task.name, policy.is_network() ? "network" : "circuit",
                  fs::path(policy_name).filename().string(), source);
  report::write_viewer(o.out, task, policy, trace, analysis ? &*analysis : nullptr, title);
  std::error_code ec;
  const auto bytes = fs::file_size(o.out, ec);
  fmt::print("wrote {} ({} steps, {:.0f} KiB): open it in a browser\n", o.out, trace.size(),
             ec ? 0.0 : static_cast<double>(bytes) / 1024);
  return 0;
}

}  // namespace

void add_view_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<ViewOptions>();
  auto* command = app.add_subcommand(
      "view",
      "Write one episode as a self-contained HTML page: the episode drawn, the circuit's "
      "potentials and currents, every neuron's trace (a network: its hidden units), all on one "
      "time axis");
  o->task.add_to(*command);
  auto* trace =
      command
          ->add_option(
              "--trace", o->trace,
              "Episode trace CSV written by `ncp trace` (with the same circuit or network)")
          ->check(CLI::ExistingFile);
  command->add_option("--seed", o->seed, "Seed of the episode to record when no --trace is given")
      ->excludes(trace);
  command
      ->add_option("--analysis", o->analysis,
                   "Importance of each neuron and synapse (the JSON of `ncp analyze`): adds "
                   "a toggle colouring the circuit by it")
      ->check(CLI::ExistingFile);
  command->add_option("--out", o->out, "The page to write (default view.html)");
  command->callback([o, &action] { action = [o] { return view(*o); }; });
}

}  // namespace ncp::cli
