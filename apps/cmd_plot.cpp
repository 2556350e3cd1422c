#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/report.hpp"

namespace ncp::cli {
namespace {

namespace fs = std::filesystem;

struct PlotOptions {
  TaskOptions task;
  std::string run_dir, circuit_file, trace, out, title;
  std::uint64_t seed = 1;
  int frames = 150;
};

void print_figure(const report::Figure& f) {
  fmt::print("wrote {} and {}\n", f.png.string(), f.svg.string());
}

// The trace of --trace, or a freshly recorded episode (--seed).
report::Trace trace_for(const PlotOptions& o, const Task& task, const Circuit& circuit) {
  if (!o.trace.empty()) return report::read_trace(o.trace);
  return report::record_trace(task, circuit, o.seed);
}

int plot_curves(const PlotOptions& o) {
  const auto curve = report::read_ensemble_curve(o.run_dir);
  const fs::path stem = o.out.empty() ? fs::path(o.run_dir) / "curves" : fs::path(o.out);
  print_figure(report::plot_curves(
      report::Tools::find(), curve,
      o.title.empty() ? fs::path(o.run_dir).filename().string() : o.title, stem));
  return 0;
}

int plot_activity(const PlotOptions& o) {
  const Task task = o.task.load_task();
  const Circuit circuit = o.task.load_circuit(task);
  const auto trace = trace_for(o, task, circuit);
  const auto tools = report::Tools::find();
  const fs::path stem = o.out.empty() ? fs::path("activity") : fs::path(o.out);
  print_figure(report::plot_activity(tools, trace, circuit, task, stem));
  const auto taus = report::time_constants(trace, circuit, task.solver.gap_junctions);
  print_figure(
      report::plot_time_constants(tools, circuit, taus, fs::path(stem).concat("-time-constants")));
  return 0;
}

int plot_wiring(const PlotOptions& o) {
  const Circuit circuit = load_circuit(o.circuit_file);
  const fs::path stem = o.out.empty() ? fs::path("wiring") : fs::path(o.out);
  print_figure(report::plot_wiring(report::Tools::find(), circuit, stem));
  return 0;
}

int plot_episode(const PlotOptions& o) {
  const Task task = o.task.load_task();
  const Circuit circuit = o.task.load_circuit(task);
  const auto trace = trace_for(o, task, circuit);
  const fs::path stem = o.out.empty() ? fs::path("episode") : fs::path(o.out);
  const auto a = report::animate_episode(report::Tools::find(), trace, task, stem, o.frames);
  fmt::print(
      "wrote {}{}\n", a.gif.string(),
      a.mp4.empty() ? " (no MP4: install the Debian package ffmpeg)" : " and " + a.mp4.string());
  return 0;
}

void add_trace_source(CLI::App& command, PlotOptions& o) {
  auto* trace = command
                    .add_option("--trace", o.trace,
                                "Episode trace CSV written by `ncp trace` (with the same circuit)")
                    ->check(CLI::ExistingFile);
  command.add_option("--seed", o.seed, "Seed of the episode to record when no --trace is given")
      ->excludes(trace);
}

}  // namespace

void add_plot_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<PlotOptions>();
  auto* plot = app.add_subcommand(
      "plot", "Draw a figure (PNG + SVG + the data as CSV) for your own run, circuit or episode");
  plot->require_subcommand(1);

  auto* curves =
      plot->add_subcommand("curves", "Learning curves of an `ncp train --out` directory");
  curves->add_option("run", o->run_dir, "Run directory")->required()->check(CLI::ExistingDirectory);
  curves->add_option("--out", o->out, "Output path without extension (default RUN/curves)");
  curves->add_option("--title", o->title, "Title of the plot");
  curves->callback([o, &action] { action = [o] { return plot_curves(*o); }; });

  auto* activity = plot->add_subcommand(
      "activity",
      "Every neuron's normalised potential over one episode (Fig. 6) and the time "
      "constants");
  o->task.add_to(*activity);
  add_trace_source(*activity, *o);
  activity->add_option("--out", o->out, "Output path without extension (default ./activity)");
  activity->callback([o, &action] { action = [o] { return plot_activity(*o); }; });

  auto* wiring = plot->add_subcommand("wiring", "Wiring diagram of a circuit");
  wiring->add_option("circuit", o->circuit_file, "Circuit file (.ncp, .bnn) or built-in name")
      ->required();
  wiring->add_option("--out", o->out, "Output path without extension (default ./wiring)");
  wiring->callback([o, &action] { action = [o] { return plot_wiring(*o); }; });

  auto* episode =
      plot->add_subcommand("episode", "Animation of one episode (GIF, and MP4 with ffmpeg)");
  o->task.add_to(*episode);
  add_trace_source(*episode, *o);
  episode->add_option("--out", o->out, "Output path without extension (default ./episode)");
  episode->add_option("--frames", o->frames, "At most this many frames")
      ->check(CLI::Range(1, 100000));
  episode->callback([o, &action] { action = [o] { return plot_episode(*o); }; });
}

}  // namespace ncp::cli
