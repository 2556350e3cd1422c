// The static figures: learning curves, neuron activity, wiring, time constants, filter study.
// Each writes the data it draws as CSV next to the picture.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "report/drawing.hpp"
#include "report/tools.hpp"

namespace ncp::report {
namespace {

std::string csv_value(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : std::string();
}

std::string file_name(const fs::path& stem, std::string_view suffix) {
  return stem.filename().string() + std::string(suffix);
}

std::string pair_label(std::string_view positive, std::string_view negative) {
  return negative.empty() ? fmt::format("{}", positive)
                          : fmt::format("{}+ / {}-", positive, negative);
}

constexpr std::string_view kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                         "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"};
std::string_view palette(std::size_t i) {
  return kPalette[i % std::size(kPalette)];
}

// One activity panel: `columns` (1-based CSV columns) drawn against the step.
std::string activity_panel(const std::string& data, const std::vector<int>& columns,
                           const std::vector<std::string>& titles, std::string_view ylabel,
                           bool normalised, bool last) {
  std::string body = fmt::format("set ylabel {}\n", gnuplot_text(ylabel));
  body += normalised ? "set yrange [-1.1:1.1]\nset ytics -1,0.5,1\n"
                     : "set autoscale y\nset ytics auto\n";
  body += last ? "set xlabel 'environment step'\nset format x '%g'\nset bmargin 3\n"
               : "unset xlabel\nset format x ''\nset bmargin 0.6\n";
  body += "plot ";
  for (std::size_t i = 0; i < columns.size(); ++i)
    body += fmt::format("{}{} skip 1 using 1:{} with lines lw 1.5 lc rgb '{}' title {}",
                        i ? ", \\\n     " : "", i ? "''" : data, columns[i], palette(i),
                        gnuplot_text(titles[i]));
  return body + "\n";
}

using Node = WiringPosition;

}  // namespace

std::vector<std::string> observation_labels(const Task& task, int count, bool network) {
  const auto env = built_in_environment(task.environment);
  std::vector<std::string> names;
  if (env) names = env->observation_names();
  const bool raw = network && task.projection.used();
  std::vector<std::string> labels;
  for (int i = 0; i < count; ++i) {
    std::string label = static_cast<std::size_t>(i) < names.size()
                            ? fmt::format("{} (obs {})", names[static_cast<std::size_t>(i)], i)
                            : fmt::format("obs {}", i);
    if (raw) label += fmt::format(" -> input {}", i);
    for (std::size_t k = 0; k < task.sensory.size() && !raw; ++k) {
      const auto& s = task.sensory[k];  // a projected channel reads a projected input, not obs i
      if (s.observation != i || s.projected) continue;
      label += network ? fmt::format(" -> input {}", k)
                       : fmt::format(" -> {}", pair_label(s.positive, s.negative));
    }
    labels.push_back(label);
  }
  return labels;
}

std::vector<std::string> action_labels(const Task& task, int count, bool network) {
  const bool raw = network && task.projection.used();
  std::vector<std::string> labels;
  for (int i = 0; i < count; ++i) {
    std::string label = fmt::format("action {}", i);
    if (raw) label += fmt::format(" <- output {}", i);
    for (std::size_t k = 0; k < task.motor.size() && !raw; ++k) {
      const auto& m = task.motor[k];  // a projected channel writes a row of the projection
      if (m.action != i || m.projected) continue;
      label += network ? fmt::format(" <- output {}", k)
                       : fmt::format(" <- {}", pair_label(m.positive, m.negative));
    }
    labels.push_back(label);
  }
  return labels;
}

std::vector<WiringPosition> layered_layout(const Circuit& circuit,
                                           std::vector<std::vector<int>>& layers) {
  const Role roles[] = {Role::sensory, Role::inter, Role::command, Role::motor};
  std::vector<Node> nodes(circuit.size());
  std::vector<bool> placed(circuit.size(), false);
  layers.clear();
  constexpr double kWidth = 4.0;
  for (int layer = 0; layer < 4; ++layer) {
    auto members = circuit.neurons_with_role(roles[layer]);
    std::vector<double> key(circuit.size(), 0.0);
    for (int n : members) {
      double sum = 0;
      int count = 0;
      for (const auto& s : circuit.synapses()) {
        const int other = s.target == n ? s.source : (s.source == n ? s.target : -1);
        if (other >= 0 && placed[other]) {
          sum += nodes[other].x;
          ++count;
        }
      }
      key[n] = count ? sum / count : kWidth / 2;
    }
    if (layer > 0)
      std::stable_sort(members.begin(), members.end(),
                       [&](int a, int b) { return key[a] < key[b]; });
    const double step = members.size() > 1 ? kWidth / static_cast<double>(members.size() - 1) : 0;
    for (std::size_t i = 0; i < members.size(); ++i) {
      const int n = members[i];
      nodes[n].x = members.size() > 1 ? step * static_cast<double>(i) : kWidth / 2;
      nodes[n].y = 3.0 - layer;
      placed[n] = true;
    }
    layers.push_back(std::move(members));
  }
  return nodes;
}

Figure plot_curves(const Tools& tools, const EnsembleCurve& curve, std::string_view title,
                   const fs::path& stem, double reference_line) {
  std::string csv = "iteration,median,min,max";
  for (std::size_t a = 0; a < curve.per_agent.size(); ++a) csv += fmt::format(",agent{}", a);
  csv += '\n';
  for (std::size_t i = 0; i < curve.iterations.size(); ++i) {
    csv += fmt::format("{},{},{},{}", curve.iterations[i], csv_value(curve.median[i]),
                       csv_value(curve.min[i]), csv_value(curve.max[i]));
    for (const auto& agent : curve.per_agent) csv += fmt::format(",{}", csv_value(agent[i]));
    csv += '\n';
  }
  write_text_file_atomically(fs::path(stem).concat(".csv"), csv);
  const auto data = gnuplot_string(file_name(stem, ".csv"));
  std::string body = fmt::format(
      "reset\nset datafile separator ','\nset title {}\nset xlabel 'iteration'\n"
      "set ylabel 'return (mean of fresh evaluation episodes)'\nset grid\nset key bottom right\n"
      "set autoscale yfix\nset offsets 0, 0, graph 0.05, graph 0.05\n"
      "plot {} skip 1 using 1:3:4 with filledcurves fc rgb '#1f77b4' fs transparent solid 0.25 "
      "noborder title 'min-max over {} agents', \\\n"
      "     '' skip 1 using 1:2 with linespoints lw 2 pt 7 ps 0.6 lc rgb '#1f77b4' title 'median'",
      gnuplot_text(title), data, curve.per_agent.size());
  if (std::isfinite(reference_line))
    body += fmt::format(
        ", \\\n     {} with lines dt 2 lw 1.5 lc rgb 'black' title "
        "'paper: final return {}'",
        reference_line, reference_line);
  return draw_figure(tools, stem, body + "\n", 800, 480);
}

Figure plot_activity(const Tools& tools, const Trace& trace, const Circuit& circuit,
                     const Task& task, const fs::path& stem) {
  const auto normalised = normalised_potentials(trace, circuit);
  std::string csv = "step";
  for (int i = 0; i < trace.observation_size; ++i) csv += fmt::format(",obs{}", i);
  for (int i = 0; i < trace.action_size; ++i) csv += fmt::format(",action{}", i);
  for (const auto& n : circuit.neurons()) csv += fmt::format(",{}", n.name);
  csv += '\n';
  for (int t = 0; t < trace.size(); ++t) {
    csv += fmt::format("{}", trace.steps[t]);
    for (double v : trace.observations[t]) csv += fmt::format(",{}", csv_value(v));
    for (double v : trace.actions[t]) csv += fmt::format(",{}", csv_value(v));
    for (double v : normalised[t]) csv += fmt::format(",{}", csv_value(v));
    csv += '\n';
  }
  write_text_file_atomically(fs::path(stem).concat(".csv"), csv);

  const auto data = gnuplot_string(file_name(stem, ".csv"));
  struct Panel {
    std::vector<int> columns;
    std::vector<std::string> titles;
    std::string ylabel;
    bool normalised;
  };
  std::vector<Panel> panels(2);
  const auto obs_labels = observation_labels(task, trace.observation_size);
  for (int i = 0; i < trace.observation_size; ++i) {
    panels[0].columns.push_back(2 + i);
    panels[0].titles.push_back(obs_labels[i]);
  }
  panels[0].ylabel = "observation";
  const auto act_labels = action_labels(task, trace.action_size);
  for (int i = 0; i < trace.action_size; ++i) {
    panels[1].columns.push_back(2 + trace.observation_size + i);
    panels[1].titles.push_back(act_labels[i]);
  }
  panels[1].ylabel = "action";
  for (const Role role : {Role::sensory, Role::inter, Role::command, Role::motor}) {
    Panel p{{}, {}, fmt::format("{}\nnormalised", to_string(role)), true};
    for (int n : circuit.neurons_with_role(role)) {
      p.columns.push_back(2 + trace.observation_size + trace.action_size + n);
      p.titles.push_back(circuit.neurons()[n].name);
    }
    if (!p.columns.empty()) panels.push_back(std::move(p));
  }
  std::string body = fmt::format(
      "reset\nset datafile separator ','\nset multiplot layout {},1 title {}\n"
      "set lmargin 12\nset rmargin 32\nset tmargin 0.6\nset grid\n"
      "set key outside right center vertical Left reverse\n",
      panels.size(),
      gnuplot_text(fmt::format("{}: one episode ({} steps); potentials: V_leak -> 0, max -> 1, "
                               "min -> -1",
                               task.name, trace.size())));
  for (std::size_t i = 0; i < panels.size(); ++i)
    body += activity_panel(data, panels[i].columns, panels[i].titles, panels[i].ylabel,
                           panels[i].normalised, i + 1 == panels.size());
  body += "unset multiplot\n";
  return draw_figure(tools, stem, body, 1000, 170 * static_cast<int>(panels.size()) + 60);
}

Figure plot_wiring(const Tools& tools, const Circuit& circuit, const fs::path& stem) {
  std::vector<std::vector<int>> layers;
  const auto nodes = layered_layout(circuit, layers);
  std::string nodes_csv = "neuron,role,x,y,cm,gleak,vleak\n";
  for (int i = 0; i < circuit.size(); ++i) {
    const auto& n = circuit.neurons()[i];
    nodes_csv += fmt::format("{},{},{},{},{},{},{}\n", n.name, to_string(n.role), nodes[i].x,
                             nodes[i].y, n.cm, n.gleak, n.vleak);
  }
  write_text_file_atomically(fs::path(stem).concat("-nodes.csv"), nodes_csv);
  std::string edges_csv = "source,target,kind,weight,sigma\n";
  double max_weight = 1e-9;
  for (const auto& s : circuit.synapses()) {
    edges_csv += fmt::format("{},{},{},{},{}\n", circuit.neurons()[s.source].name,
                             circuit.neurons()[s.target].name, to_string(s.kind), s.weight,
                             s.is_chemical() ? csv_value(s.sigma) : std::string());
    max_weight = std::max(max_weight, s.weight);
  }
  write_text_file_atomically(fs::path(stem).concat(".csv"), edges_csv);

  constexpr double kRadius = 0.2;
  std::string body =
      "reset\nset size ratio -1\nunset border\nunset tics\nset xrange [-0.9:4.5]\n"
      "set yrange [-0.45:3.45]\nset key outside bottom center horizontal\n"
      "set title 'wiring: colour = polarity, line width = weight (|w| / max |w|)'\n";
  const Role roles[] = {Role::sensory, Role::inter, Role::command, Role::motor};
  for (int layer = 0; layer < 4; ++layer)
    body += fmt::format("set label {} at -0.85,{} left font ',10' tc rgb '{}'\n",
                        gnuplot_text(to_string(roles[layer])), 3.0 - layer, kRoleColours[layer]);
  for (const auto& s : circuit.synapses()) {
    const Node a = nodes[s.source], b = nodes[s.target];
    double dx = b.x - a.x, dy = b.y - a.y;
    const double length = std::hypot(dx, dy);
    if (length < 1e-9) continue;  // a self-synapse has no straight line to draw
    dx /= length;
    dy /= length;
    // A synapse in the opposite direction exists: draw both beside each other.
    bool reverse = false;
    for (const auto& r : circuit.synapses())
      reverse |= r.source == s.target && r.target == s.source && r.is_chemical() == s.is_chemical();
    const double shift = reverse && s.is_chemical() ? 0.05 : 0.0;
    const double ox = -dy * shift, oy = dx * shift;
    const double lw = 0.6 + 3.4 * s.weight / max_weight;
    const auto colour = s.kind == SynapseKind::excitatory   ? kExcitatoryColour
                        : s.kind == SynapseKind::inhibitory ? kInhibitoryColour
                                                            : kGapColour;
    body += fmt::format("set arrow from {},{} to {},{} {} lw {:.2f} lc rgb '{}' {}\n",
                        a.x + dx * kRadius + ox, a.y + dy * kRadius + oy, b.x - dx * kRadius + ox,
                        b.y - dy * kRadius + oy,
                        s.is_chemical() ? "head filled size 0.09,25" : "nohead dt (6,4)", lw,
                        colour, s.is_chemical() ? "" : "front");
  }
  for (int i = 0; i < circuit.size(); ++i) {
    const auto& n = circuit.neurons()[i];
    const int layer = static_cast<int>(n.role == Role::sensory   ? 0
                                       : n.role == Role::inter   ? 1
                                       : n.role == Role::command ? 2
                                                                 : 3);
    body += fmt::format(
        "set object circle at {},{} size {} front fc rgb '{}' fs solid 0.35 border lc rgb '{}' "
        "lw 1.5\nset label {} at {},{} center front font ',9'\n",
        nodes[i].x, nodes[i].y, kRadius, kRoleColours[layer], kRoleColours[layer],
        gnuplot_text(n.name), nodes[i].x, nodes[i].y);
  }
  body += fmt::format(
      "plot NaN with lines lw 2 lc rgb '{}' title 'excitatory', NaN with lines lw 2 lc rgb "
      "'{}' title 'inhibitory', NaN with lines lw 2 dt (6,4) lc rgb '{}' title 'gap junction'\n",
      kExcitatoryColour, kInhibitoryColour, kGapColour);
  return draw_figure(tools, stem, body, 760, 640);
}

Figure plot_time_constants(const Tools& tools, const Circuit& circuit,
                           const std::vector<TimeConstantRange>& taus, const fs::path& stem) {
  std::string csv = "neuron,role,cm,conductance_min,conductance_max,tau_min,tau_max\n";
  for (int i = 0; i < circuit.size(); ++i) {
    const auto& n = circuit.neurons()[i];
    csv += fmt::format("{},{},{},{},{},{},{}\n", n.name, to_string(n.role), n.cm,
                       taus[i].conductance_min, taus[i].conductance_max, taus[i].tau_min,
                       taus[i].tau_max);
  }
  write_text_file_atomically(fs::path(stem).concat(".csv"), csv);
  const auto data = gnuplot_string(file_name(stem, ".csv"));
  const std::string body = fmt::format(
      "reset\nset datafile separator ','\nset logscale y\nset grid ytics mytics\n"
      "set ylabel 'time constant C_m / total conductance [s]'\nset xlabel 'neuron'\n"
      "set title 'time constant range over the episode (bar: min to max)'\n"
      "set xrange [-0.6:{}]\nset key top left\nset format y '%g'\n"
      "plot {} skip 1 using 0:6:(0):($7-$6):xtic(1) with vectors nohead lw 8 lc rgb '#1f77b4' "
      "title 'min .. max', \\\n"
      "     '' skip 1 using 0:6 with points pt 7 ps 0.8 lc rgb 'black' title 'min', \\\n"
      "     '' skip 1 using 0:7 with points pt 5 ps 0.8 lc rgb '#d62728' title 'max'\n",
      circuit.size() - 0.4, data);
  return draw_figure(tools, stem, body, 800, 440);
}

Figure plot_filter_study(const Tools& tools, const std::vector<FilterStudyPoint>& points,
                         std::string_view title, const fs::path& stem) {
  std::string csv = "k,run,final_return\n";
  std::map<int, std::vector<double>> by_k;
  for (const auto& p : points) {
    csv += fmt::format("{},{},{}\n", p.k, p.run, p.final_return);
    by_k[p.k].push_back(p.final_return);
  }
  write_text_file_atomically(fs::path(stem).concat(".csv"), csv);
  std::string summary = "k,mean,std,min,max,runs\n";
  for (const auto& [k, values] : by_k) {
    const auto s = summarize(values);
    summary += fmt::format("{},{},{},{},{},{}\n", k, s.mean, s.std, s.min, s.max, values.size());
  }
  write_text_file_atomically(fs::path(stem).concat("-summary.csv"), summary);
  if (by_k.empty()) throw Error(fmt::format("{}: no filter-study results to draw", title));
  const std::string body = fmt::format(
      "reset\nset datafile separator ','\nset title {}\nset xlabel 'filter size k (mean of the "
      "worst k of N rollouts)'\nset ylabel 'final mean return'\nset grid\nset key top left\n"
      "set xrange [{}:{}]\nset offsets 0, 0, graph 0.05, graph 0.05\n"
      "plot {} skip 1 using 1:2:3 with yerrorlines lw 2 pt 7 lc rgb '#1f77b4' title 'mean +- "
      "std over runs', \\\n"
      "     {} skip 1 using 1:3 with points pt 6 ps 1.2 lc rgb '#ff7f0e' title 'single runs'\n",
      gnuplot_text(title), by_k.begin()->first - 1, by_k.rbegin()->first + 1,
      gnuplot_string(file_name(stem, "-summary.csv")), gnuplot_string(file_name(stem, ".csv")));
  return draw_figure(tools, stem, body, 720, 440);
}

}  // namespace ncp::report
