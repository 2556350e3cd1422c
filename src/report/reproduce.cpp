// `ncp reproduce`: the paper's five experiments, the filter-size study, and the report.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <nlohmann/json.hpp>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/search.hpp"
#include "report/html.hpp"

namespace ncp::report {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Table 2 and the success rates of results.md.
constexpr PaperRow kPaper[] = {
    {"invpend-roboschool", "Inverted pendulum (with centring bonus)", 1168.5, 21.7, 394.1, 80.9,
     1.00},
    {"mountaincar-gym", "Mountain car (Gym)", 91.5, 6.6, 28.1, 9.6, 0.25},
    {"mountaincar-rllab", "Mountain car (rllab)", -61.3, 1.4, -196.3, 78.0, 0.42},
    {"cartpole-rllab", "Cart-pole balancing (rllab)", 3716.1, 240.1, 1230.3, 272.2, 0.42},
    {"parking", "Parking", -0.49, 0.63, -6.13, 1.41, 1.00},
};

const PaperRow* paper_row(std::string_view task) {
  for (const auto& row : kPaper)
    if (row.task == task) return &row;
  return nullptr;
}

// Iterations of the quick budget: enough for at least three tasks to meet their success
// criterion with the paper's method (seed 1, agents 0-3 of the recorded 12-agent runs: Gym
// mountain car first >= 90 at 750-1750 iterations, the pendulum at 1000 at 7750-8000, parking
// at 1750-2250 from the original's circuit and 5000-6250 from the untrained one), within 20
// minutes on 2 cores from measured costs per iteration (pendulum 7.6 ms, cart-pole 6.2 ms, Gym
// mountain car 2.8 ms, parking 0.4 ms; Box2D's mountain car 40 ms per episode). The paper's
// budgets are 20,000 to 50,000 (docs/results.md).
int quick_iterations(std::string_view task) {
  if (task == "invpend-roboschool") return 12000;
  if (task == "mountaincar-gym") return 4000;
  if (task == "mountaincar-rllab") return 80;
  if (task == "cartpole-rllab") return 15000;
  if (task == "parking") return 10000;
  return 200;
}

int scaled(int value, double scale) {
  return std::max(1, static_cast<int>(std::lround(value * scale)));
}

RunSettings settings_for(const Task& task, Budget budget, double scale) {
  RunSettings s;
  s.rollouts = task.objective.rollouts;
  s.filter = task.objective.filter;
  switch (budget) {
    case Budget::full:
      s.agents = task.search.agents;
      s.iterations = task.search.iterations;
      s.eval_interval = task.search.eval_interval;
      s.eval_episodes = task.search.eval_episodes;
      s.success_episodes = task.success.episodes;
      break;
    case Budget::quick:
      s.agents = 4;
      s.iterations = quick_iterations(task.name);
      s.eval_episodes = 10;
      s.success_episodes = std::min(task.success.episodes, 20);
      break;
    case Budget::tiny:
      s.agents = 2;
      s.iterations = 2;
      s.rollouts = std::min(s.rollouts, 2);
      s.filter = std::min(s.filter, s.rollouts);
      s.eval_episodes = 1;
      s.success_episodes = std::min(task.success.episodes, 2);
      break;
  }
  s.iterations = scaled(s.iterations, scale);
  if (budget != Budget::full) s.eval_interval = std::max(1, s.iterations / 10);
  return s;
}

Task with_settings(Task task, const RunSettings& s) {
  task.objective.rollouts = s.rollouts;
  task.objective.filter = s.filter;
  task.search.eval_interval = s.eval_interval;
  task.search.eval_episodes = s.eval_episodes;
  task.success.episodes = s.success_episodes;
  task.search.method = SearchMethod::paper;  // the paper's protocol, whatever the default
  return task;
}

// The circuit the original script started this task from (search.md): parking's pre-shaped
// 13-neuron circuit of the release, when that file is at hand (it is GPL data, not shipped);
// otherwise, and for every other task, the task's own.
Circuit start_circuit(const Task& task, const fs::path& reference_dir, std::string& note) {
  if (task.name == "parking" && !reference_dir.empty()) {
    const auto file = reference_dir / "parking_tw_13neurons.bnn";
    std::error_code ec;
    if (fs::is_regular_file(file, ec)) {
      note = fmt::format("started from the original's parking circuit {}", file.string());
      return load_circuit(file.string());
    }
    note = fmt::format(
        "{} not found: started from the untrained built-in parking circuit, not the "
        "original's pre-shaped one (docs/training.md)",
        file.string());
  }
  return load_task_circuit(task);
}

// Reports each agent's progress at most every 20 s.
class ProgressLog {
 public:
  ProgressLog(std::string name, int agents, const std::function<void(const std::string&)>& log)
      : name_(std::move(name)), done_(agents, 0), log_(log), last_(Clock::now()) {}
  void operator()(const Progress& p) {
    std::lock_guard lock(mutex_);
    done_[p.agent] = p.iteration;
    if (seconds_since(last_) < 20) return;
    last_ = Clock::now();
    long sum = 0;
    for (int d : done_) sum += d;
    log_(fmt::format("  {}: {} of {} agent-iterations", name_, sum,
                     static_cast<long>(p.iterations) * static_cast<long>(done_.size())));
  }

 private:
  std::string name_;
  std::vector<int> done_;
  const std::function<void(const std::string&)>& log_;
  Clock::time_point last_;
  std::mutex mutex_;
};

TrainResult run_training(const Task& task, const Circuit& initial, const RunSettings& s,
                         std::uint64_t seed, const fs::path& dir,
                         const std::function<void(const std::string&)>& log) {
  TrainOptions options;
  options.agents = s.agents;
  options.iterations = s.iterations;
  options.seed = seed;
  options.out_dir = dir;
  std::error_code ec;
  options.resume = fs::exists(dir / "run.json", ec);  // continue an interrupted reproduce
  ProgressLog progress(task.name, s.agents, log);
  return train(task, initial, options, [&progress](const Progress& p) { progress(p); });
}

TaskReport run_task(const Tools& tools, const Task& base, const ReproduceOptions& o,
                    const std::function<void(const std::string&)>& log) {
  TaskReport r;
  r.settings = settings_for(base, o.budget, o.budget_scale);
  r.task = with_settings(base, r.settings);
  r.paper = paper_row(base.name);
  const fs::path dir = o.out_dir / base.name;
  log(fmt::format("{}: training {} agents x {} iterations (N = {}, k = {})", base.name,
                  r.settings.agents, r.settings.iterations, r.settings.rollouts,
                  r.settings.filter));
  const auto start = Clock::now();
  std::string note;
  const Circuit initial = start_circuit(base, o.reference_dir, note);
  if (!note.empty()) {
    log(fmt::format("{}: {}", base.name, note));
    r.notes.push_back(note);
  }
  r.result = run_training(r.task, initial, r.settings, o.seed, dir / "run", log);
  r.train_seconds = seconds_since(start);
  log(fmt::format("{}: trained in {:.0f} s; success rate {:.0f}%", base.name, r.train_seconds,
                  100 * r.result.success_rate));
  r.curve = read_ensemble_curve(dir / "run");
  const auto attempt = [&r](std::string_view what, const auto& draw) {
    try {
      draw();
    } catch (const Error& e) {
      r.notes.push_back(fmt::format("{} not drawn: {}", what, e.what()));
    }
  };
  attempt("learning curves", [&] {
    r.curves =
        plot_curves(tools, r.curve,
                    fmt::format("{}: learning curves ({} agents)", base.name, r.settings.agents),
                    dir / "curves", r.paper ? r.paper->final_mean : std::nan(""));
  });
  const int frames = o.budget == Budget::tiny ? 6 : 150;
  r.figures =
      make_circuit_figures(tools, r.task, r.result.agents[r.result.best_agent].policy.circuit(),
                           dir / "best", 1, frames);
  return r;
}

struct FilterStudySpec {
  std::vector<int> ks;
  int runs;
  int iterations;
};

FilterStudySpec filter_spec(const Task& task, Budget budget, double scale) {
  const bool pendulum = task.name == "invpend-roboschool";
  switch (budget) {
    case Budget::full:
      return {{1, 5, 10, 15, 20}, 10, pendulum ? 15000 : 50000};
    case Budget::quick:
      return {{2, 10, 20}, 3, scaled(pendulum ? 40 : 300, scale)};
    case Budget::tiny:
      break;
  }
  return {{1, 2}, 2, 1};
}

FilterStudy run_filter_study(const Tools& tools, const Task& base, const ReproduceOptions& o,
                             const std::function<void(const std::string&)>& log) {
  FilterStudy study;
  study.task = base.name;
  const auto spec = filter_spec(base, o.budget, o.budget_scale);
  study.iterations = spec.iterations;
  study.runs = spec.runs;
  const auto start = Clock::now();
  for (int k : spec.ks) {
    RunSettings s = settings_for(base, o.budget, o.budget_scale);
    s.agents = spec.runs;
    s.iterations = spec.iterations;
    s.eval_interval = std::max(1, spec.iterations / 5);
    s.rollouts = o.budget == Budget::tiny ? 2 : 20;
    s.filter = std::min(k, s.rollouts);
    log(fmt::format("filter study {}: k = {} of N = {}, {} runs x {} iterations", base.name,
                    s.filter, s.rollouts, s.agents, s.iterations));
    const auto result =
        run_training(with_settings(base, s), load_task_circuit(base), s, o.seed,
                     o.out_dir / "filter-study" / base.name / fmt::format("k{:02}", k), log);
    for (const auto& a : result.agents) study.points.push_back({s.filter, a.agent, a.final_mean});
    study.rollouts = s.rollouts;
  }
  study.seconds = seconds_since(start);
  try {
    study.figure = plot_filter_study(
        tools, study.points,
        fmt::format("{}: final return against k (N = {}, {} iterations, {} runs each)", base.name,
                    study.rollouts, study.iterations, study.runs),
        o.out_dir / "filter-study" / base.name);
  } catch (const Error& e) {
    study.notes.push_back(fmt::format("filter-study plot not drawn: {}", e.what()));
  }
  return study;
}

json mean_std_json(const std::optional<MeanStd>& v) {
  return v ? json{{"mean", v->mean}, {"std", v->std}} : json();
}

json table_json(const std::vector<TaskReport>& tasks) {
  json rows = json::array();
  for (const auto& t : tasks) {
    std::vector<double> finals;
    for (const auto& a : t.result.agents) finals.push_back(a.final_mean);
    const auto all = summarize(finals);
    json row{{"task", t.task.name},
             {"agents", t.settings.agents},
             {"iterations", t.settings.iterations},
             {"rollouts", t.settings.rollouts},
             {"filter", t.settings.filter},
             {"success_threshold", t.task.success.threshold},
             {"success_rate", t.result.success_rate},
             {"method", to_string(t.task.search.method)},
             {"final_return_successful", mean_std_json(t.result.final_return)},
             {"average_over_training_successful", mean_std_json(t.result.average_over_training)},
             {"average_objective_over_training_successful",
              mean_std_json(t.result.average_objective_over_training)},
             {"final_return_all_agents", {{"mean", all.mean}, {"std", all.std}}},
             {"train_seconds", t.train_seconds}};
    if (t.paper)
      row["paper"] = {
          {"final_return", {{"mean", t.paper->final_mean}, {"std", t.paper->final_std}}},
          {"average_over_training",
           {{"mean", t.paper->average_mean}, {"std", t.paper->average_std}}},
          {"success_rate", t.paper->success_rate}};
    rows.push_back(row);
  }
  return rows;
}

std::string table_csv(const std::vector<TaskReport>& tasks) {
  std::string csv =
      "task,agents,iterations,success_rate,final_mean,final_std,average_mean,average_std,"
      "final_all_mean,final_all_std,paper_final_mean,paper_final_std,paper_average_mean,"
      "paper_average_std,paper_success_rate\n";
  for (const auto& t : tasks) {
    std::vector<double> finals;
    for (const auto& a : t.result.agents) finals.push_back(a.final_mean);
    const auto all = summarize(finals);
    const auto num = [](bool ok, double v) { return ok ? fmt::format("{}", v) : std::string(); };
    const auto& final_return = t.result.final_return;
    const auto& average = t.result.average_over_training;
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", t.task.name,
                       t.settings.agents, t.settings.iterations, t.result.success_rate,
                       num(final_return.has_value(), final_return ? final_return->mean : 0),
                       num(final_return.has_value(), final_return ? final_return->std : 0),
                       num(average.has_value(), average ? average->mean : 0),
                       num(average.has_value(), average ? average->std : 0), all.mean, all.std,
                       num(t.paper != nullptr, t.paper ? t.paper->final_mean : 0),
                       num(t.paper != nullptr, t.paper ? t.paper->final_std : 0),
                       num(t.paper != nullptr, t.paper ? t.paper->average_mean : 0),
                       num(t.paper != nullptr, t.paper ? t.paper->average_std : 0),
                       num(t.paper != nullptr, t.paper ? t.paper->success_rate : 0));
  }
  return csv;
}

std::string_view budget_name(Budget b) {
  return b == Budget::full ? "full" : b == Budget::quick ? "quick" : "tiny";
}

}  // namespace

std::vector<std::string> paper_tasks() {
  std::vector<std::string> names;
  for (const auto& row : kPaper) names.emplace_back(row.task);
  return names;
}

fs::path reproduce(const ReproduceOptions& o, const std::function<void(const std::string&)>& log) {
  if (!(o.budget_scale > 0) || !std::isfinite(o.budget_scale))
    throw Error(fmt::format("--budget-scale must be a positive number, got {}", o.budget_scale));
  const auto builtin = builtin_task_names();
  ReportData data;
  data.budget = std::string(budget_name(o.budget));
  data.budget_scale = o.budget_scale;
  data.seed = o.seed;
  data.tools = Tools::find();
  if (data.tools.gnuplot.empty()) {
    try {
      data.tools.require_gnuplot();
    } catch (const Error& e) {
      data.notes.push_back(e.what());
      log(fmt::format("note: {}", e.what()));
    }
  }
  std::vector<Task> tasks;
  for (const auto& name : o.tasks.empty() ? paper_tasks() : o.tasks) {
    if (std::find(builtin.begin(), builtin.end(), name) == builtin.end()) {
      const auto note = fmt::format(
          "task '{}' skipped: it is not a built-in task of this build "
          "(see `ncp tasks`)",
          name);
      data.notes.push_back(note);
      log("note: " + note);
      continue;
    }
    tasks.push_back(load_task(name));
  }
  if (tasks.empty()) throw Error("ncp reproduce: none of the requested tasks is available");
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec)
    throw Error(fmt::format("{}: cannot create directory: {}", o.out_dir.string(), ec.message()));
  const auto start = Clock::now();
  for (const auto& task : tasks) data.tasks.push_back(run_task(data.tools, task, o, log));
  if (o.filter_study)
    for (const auto& task : tasks)
      if (task.name == "mountaincar-gym" || task.name == "invpend-roboschool")
        data.filter_studies.push_back(run_filter_study(data.tools, task, o, log));
  data.total_seconds = seconds_since(start);
  write_text_file_atomically(o.out_dir / "table2.csv", table_csv(data.tasks));
  write_text_file_atomically(o.out_dir / "table2.json", table_json(data.tasks).dump(2) + "\n");
  const auto report = o.out_dir / "report.html";
  write_text_file_atomically(report, render_html(data, o.out_dir));
  log(fmt::format("report written to {} ({:.0f} s)", report.string(), data.total_seconds));
  return report;
}

}  // namespace ncp::report
