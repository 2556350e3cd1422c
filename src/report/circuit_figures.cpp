// Every per-circuit picture of one task: Fig. 6 activity, time constants, wiring, animation,
// and the episode viewer's page.
#include <fmt/format.h>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/report.hpp"

namespace ncp::report {

CircuitFigures make_circuit_figures(const Tools& tools, const Task& task, const Circuit& circuit,
                                    const fs::path& dir, std::uint64_t seed, int max_frames) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(fmt::format("{}: cannot create directory: {}", dir.string(), ec.message()));
  CircuitFigures out;
  out.trace = record_trace(task, circuit, seed, &out.episode);
  write_trace(out.trace, dir / "trace.csv");
  save_circuit(circuit, dir / "circuit.ncp");
  out.taus = time_constants(out.trace, circuit, task.solver.gap_junctions);
  // Each picture on its own: one failure (a missing tool) must not hide the others' data.
  const auto attempt = [&out](std::string_view what, const auto& draw) {
    try {
      draw();
    } catch (const Error& e) {
      out.notes.push_back(fmt::format("{} not drawn: {}", what, e.what()));
    }
  };
  attempt("activity",
          [&] { out.activity = plot_activity(tools, out.trace, circuit, task, dir / "activity"); });
  attempt("time constants", [&] {
    out.time_constants = plot_time_constants(tools, circuit, out.taus, dir / "time-constants");
  });
  attempt("wiring", [&] { out.wiring = plot_wiring(tools, circuit, dir / "wiring"); });
  attempt("animation", [&] {
    out.animation = animate_episode(tools, out.trace, task, dir / "episode", max_frames);
  });
  attempt("episode viewer", [&] {
    write_viewer(dir / "view.html", task, circuit, out.trace, nullptr,
                 fmt::format("{}: the best circuit, seed {}", task.name, seed));
    out.view = dir / "view.html";
  });
  if (tools.ffmpeg.empty())
    out.notes.push_back(
        "no MP4 animation: ffmpeg is not on PATH (install the Debian package "
        "ffmpeg); the GIF is there");
  return out;
}

}  // namespace ncp::report
