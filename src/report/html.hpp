#pragma once
// What the reproduce report holds, and its HTML rendering (not public API).
#include <string>
#include <string_view>
#include <vector>

#include "ncp/report.hpp"
#include "ncp/search.hpp"

namespace ncp::report {

struct PaperRow {
  std::string_view task, label;
  double final_mean, final_std, average_mean, average_std, success_rate;
};

// The budget one experiment ran with.
struct RunSettings {
  int agents = 0, iterations = 0, rollouts = 0, filter = 0;
  int eval_interval = 0, eval_episodes = 0, success_episodes = 0;
};

struct TaskReport {
  Task task;  // with the settings applied
  RunSettings settings;
  const PaperRow* paper = nullptr;
  TrainResult result;
  double train_seconds = 0;
  EnsembleCurve curve;
  Figure curves;
  CircuitFigures figures;
  std::vector<std::string> notes;
};

struct FilterStudy {
  std::string task;
  int rollouts = 0, iterations = 0, runs = 0;
  std::vector<FilterStudyPoint> points;
  double seconds = 0;
  Figure figure;
  std::vector<std::string> notes;
};

struct ReportData {
  std::string budget;
  double budget_scale = 1;
  std::uint64_t seed = 1;
  Tools tools;
  std::vector<TaskReport> tasks;
  std::vector<FilterStudy> filter_studies;
  std::vector<std::string> notes;
  double total_seconds = 0;
};

// `text` with < > & " as HTML entities, for element text and attribute values.
std::string html_escape(std::string_view text);

// One self-contained page: pictures inline (base64), links to the data files under `out_dir`.
std::string render_html(const ReportData& data, const fs::path& out_dir);

}  // namespace ncp::report
