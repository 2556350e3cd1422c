#pragma once
// Running gnuplot and ffmpeg for the report module (not public API).
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "ncp/report.hpp"

namespace ncp::report {

// Runs PROGRAM ARGS (no shell), stdout and stderr into `log`; throws ncp::Error with the
// log's last lines when it fails.
void run_tool(const fs::path& program, const std::vector<std::string>& args, const fs::path& log);

// Literals for gnuplot scripts: a path in single quotes, a label in double quotes.
std::string gnuplot_string(const fs::path& path);
std::string gnuplot_text(std::string_view text);

// Writes STEM.gp that draws `body` (gnuplot commands, starting from `reset`) once as
// STEM.png and once as STEM.svg, in STEM's directory, and runs it.
Figure draw_figure(const Tools& tools, const fs::path& stem, const std::string& body, int width,
                   int height);

// Colours shared by the figures.
inline constexpr std::string_view kRoleColours[] = {"#1f77b4", "#7f7f7f", "#9467bd", "#d62728"};
inline constexpr std::string_view kExcitatoryColour = "#2ca02c";
inline constexpr std::string_view kInhibitoryColour = "#d62728";
inline constexpr std::string_view kGapColour = "#1f77b4";

}  // namespace ncp::report
