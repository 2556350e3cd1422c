// The reproduce report as one self-contained HTML page.
#include "report/html.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace ncp::report {

std::string html_escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// An inline picture, or nothing when it was not drawn.
std::string image(const fs::path& path, std::string_view mime, std::string_view alt) {
  std::error_code ec;
  if (path.empty() || !fs::exists(path, ec)) return {};
  return fmt::format("<img alt=\"{}\" src=\"data:{};base64,{}\">\n", html_escape(alt), mime,
                     base64(read_bytes(path)));
}

std::string link(const fs::path& path, const fs::path& out_dir) {
  const auto relative = fs::relative(path, out_dir).generic_string();
  return fmt::format("<a href=\"{0}\">{0}</a>", html_escape(relative));
}

std::string mean_std(double mean, double std, int decimals = 1) {
  return fmt::format("{:.{}f} &plusmn; {:.{}f}", mean, decimals, std, decimals);
}

std::string notes_list(const std::vector<std::string>& notes) {
  if (notes.empty()) return {};
  std::string out = "<ul class=\"notes\">\n";
  for (const auto& n : notes) out += fmt::format("<li>{}</li>\n", html_escape(n));
  return out + "</ul>\n";
}

std::string table2(const ReportData& data) {
  std::string out =
      "<table>\n<tr><th rowspan=2>environment</th><th colspan=2>final return</th>"
      "<th colspan=2>average return over training</th><th colspan=2>success rate</th>"
      "<th rowspan=2>this run, all agents: final return; average over training</th><th "
      "rowspan=2>this run: budget "
      "(agents &times; iterations, N, k)</th></tr>\n"
      "<tr><th>paper</th><th>this run</th><th>paper</th><th>this run</th><th>paper</th><th>this "
      "run</th></tr>\n";
  for (const auto& t : data.tasks) {
    std::vector<double> finals, averages;
    for (const auto& a : t.result.agents) {
      finals.push_back(a.final_mean);
      averages.push_back(a.average_over_training);
    }
    const auto all = summarize(finals);
    const auto all_average = summarize(averages);
    const auto& final_return = t.result.final_return;
    const auto& average = t.result.average_over_training;
    const int decimals = t.task.name == "parking" ? 2 : 1;
    out += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.0f}% "
        "({} of {})</td><td>{}</td><td>{} &times; {}, N = {}, k = {}</td></tr>\n",
        html_escape(t.paper ? std::string(t.paper->label) : t.task.name),
        t.paper ? mean_std(t.paper->final_mean, t.paper->final_std, decimals) : "-",
        final_return ? mean_std(final_return->mean, final_return->std, decimals) : "none solved",
        t.paper ? mean_std(t.paper->average_mean, t.paper->average_std, decimals) : "-",
        average ? mean_std(average->mean, average->std, decimals) : "-",
        t.paper ? fmt::format("{:.0f}%", 100 * t.paper->success_rate) : "-",
        100 * t.result.success_rate, std::lround(t.result.success_rate * t.settings.agents),
        t.settings.agents,
        mean_std(all.mean, all.std, decimals) + "; " +
            mean_std(all_average.mean, all_average.std, decimals),
        t.settings.agents, t.settings.iterations, t.settings.rollouts, t.settings.filter);
  }
  return out + "</table>\n";
}

std::string time_constant_table(const TaskReport& t) {
  const auto& circuit = t.result.agents[t.result.best_agent].policy.circuit();
  std::string out =
      "<table>\n<tr><th>neuron</th><th>role</th><th>C_m</th><th>G_leak</th><th>V_leak [mV]</th>"
      "<th>total conductance min .. max</th><th>&tau; min [s]</th><th>&tau; max [s]</th></tr>\n";
  for (int i = 0; i < circuit.size(); ++i) {
    const auto& n = circuit.neurons()[i];
    const auto& tau = t.figures.taus[i];
    out += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{:.4g}</td><td>{:.4g}</td><td>{:.2f}</td><td>{:.4g} .. "
        "{:.4g}</td><td>{:.4g}</td><td>{:.4g}</td></tr>\n",
        html_escape(n.name), to_string(n.role), n.cm, n.gleak, n.vleak, tau.conductance_min,
        tau.conductance_max, tau.tau_min, tau.tau_max);
  }
  return out + "</table>\n";
}

std::string task_section(const TaskReport& t, const fs::path& out_dir) {
  const auto& f = t.figures;
  std::string out = fmt::format("<h2 id=\"{0}\">{0}</h2>\n<p>{1}</p>\n", html_escape(t.task.name),
                                html_escape(t.task.description));
  out += fmt::format(
      "<p>Budget: {} agents &times; {} iterations, N = {} rollouts, filter k = {}, evaluation "
      "every {} iterations over {} episodes, final return over {} episodes, success threshold "
      "{}; trained in {:.0f} s. Best agent: {} (final return {:.3f}).</p>\n",
      t.settings.agents, t.settings.iterations, t.settings.rollouts, t.settings.filter,
      t.settings.eval_interval, t.settings.eval_episodes, t.settings.success_episodes,
      t.task.success.threshold, t.train_seconds, t.result.best_agent,
      t.result.agents[t.result.best_agent].final_mean);
  out +=
      "<h3>Learning curves (Fig. 5)</h3>\n" + image(t.curves.png, "image/png", "learning curves");
  out += fmt::format(
      "<h3>Neuron activity over one episode (Fig. 6)</h3>\n<p>Episode seed 1 of "
      "the best agent: {} steps, return {:.3f} (environment {:.3f}).</p>\n",
      f.episode.steps, f.episode.training_return, f.episode.environment_return);
  out += image(f.activity.png, "image/png", "neuron activity");
  out += "<h3>Time constants</h3>\n" + time_constant_table(t) +
         image(f.time_constants.png, "image/png", "time constants");
  out += "<h3>Wiring of the learned circuit</h3>\n" + image(f.wiring.png, "image/png", "wiring");
  out += "<h3>The episode</h3>\n" + image(f.animation.gif, "image/gif", "episode animation");
  if (!f.view.empty())
    out += fmt::format(
        "<p>The episode step by step, with the circuit's potentials and currents: {}</p>\n",
        link(f.view, out_dir));
  const fs::path dir = out_dir / t.task.name;
  out += fmt::format(
      "<p class=\"files\">Data: {}, {}, {}, {}, {}, {}{}. Run: {}.</p>\n",
      link(dir / "curves.csv", out_dir), link(dir / "best/trace.csv", out_dir),
      link(dir / "best/activity.csv", out_dir), link(dir / "best/time-constants.csv", out_dir),
      link(dir / "best/wiring.csv", out_dir), link(dir / "best/circuit.ncp", out_dir),
      f.animation.mp4.empty() ? std::string() : fmt::format(", {}", link(f.animation.mp4, out_dir)),
      link(dir / "run/summary.json", out_dir));
  std::vector<std::string> notes = t.notes;
  notes.insert(notes.end(), f.notes.begin(), f.notes.end());
  return out + notes_list(notes);
}

std::string filter_section(const std::vector<FilterStudy>& studies, const fs::path& out_dir) {
  if (studies.empty()) return {};
  std::string out =
      "<h2 id=\"filter\">Filter-size study (Fig. 5F)</h2>\n<p>Final mean return after training "
      "against the filter size k (the objective is the mean of the worst k of N rollouts). The "
      "paper: mountain car (sparse reward) prefers large k, the pendulum (graded reward) small "
      "k slightly.</p>\n";
  for (const auto& s : studies) {
    out += fmt::format("<h3>{}</h3>\n<p>N = {}, {} iterations, {} runs per k ({:.0f} s).</p>\n",
                       html_escape(s.task), s.rollouts, s.iterations, s.runs, s.seconds);
    out += image(s.figure.png, "image/png", "filter study");
    std::map<int, std::vector<double>> by_k;
    for (const auto& p : s.points) by_k[p.k].push_back(p.final_return);
    out +=
        "<table>\n<tr><th>k</th><th>final return (mean &plusmn; std over runs)</th><th>min</th>"
        "<th>max</th></tr>\n";
    for (const auto& [k, values] : by_k) {
      const auto st = summarize(values);
      out += fmt::format("<tr><td>{}</td><td>{}</td><td>{:.2f}</td><td>{:.2f}</td></tr>\n", k,
                         mean_std(st.mean, st.std, 2), st.min, st.max);
    }
    out += "</table>\n" + notes_list(s.notes);
    out += fmt::format("<p class=\"files\">Data: {}</p>\n",
                       link(out_dir / "filter-study" / (s.task + ".csv"), out_dir));
  }
  return out;
}

constexpr std::string_view kStyle = R"(
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; }
table { border-collapse: collapse; margin: 1em 0; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }
th { background: #eee; }
td:first-child { text-align: left; }
img { max-width: 100%; display: block; margin: 0.5em 0; }
.notes { color: #a33; }
.files { font-size: 0.9em; color: #555; }
)";

}  // namespace

std::string render_html(const ReportData& data, const fs::path& out_dir) {
  std::string out = fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>ncp "
      "reproduce: Neuronal Circuit Policies</title>\n<style>{}</style>\n</head>\n<body>\n"
      "<h1>Neuronal Circuit Policies: reproduction report</h1>\n"
      "<p>Budget <b>{}</b> (scale {}), seed {}, {:.0f} s in all. The paper's numbers are from "
      "results.md (12 agents, Table S3 budgets); a reduced budget trains far less, so its returns "
      "are not expected to match. Table 2 takes its final return and average return over "
      "training over the successful agents, as the paper does; the column \"all agents\" shows "
      "the ensemble as a whole.</p>\n",
      kStyle, html_escape(data.budget), data.budget_scale, data.seed, data.total_seconds);
  out += notes_list(data.notes);
  out += "<h2 id=\"table2\">Table 2</h2>\n" + table2(data);
  out += fmt::format("<p class=\"files\">Data: {}, {}</p>\n", link(out_dir / "table2.csv", out_dir),
                     link(out_dir / "table2.json", out_dir));
  for (const auto& t : data.tasks) out += task_section(t, out_dir);
  out += filter_section(data.filter_studies, out_dir);
  return out + "</body>\n</html>\n";
}

}  // namespace ncp::report
