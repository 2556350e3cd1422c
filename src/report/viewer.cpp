// `ncp view`: one self-contained HTML page of one episode (docs/viewer.md). The page's code
// is plain files (src/report/viewer/) compiled into the library; this puts the episode's
// data beside it. Everything the page draws is computed here, so that it only sets attributes.
#include <fmt/format.h>

#include <algorithm>

#include "env/embedded_data.hpp"
#include "ncp/error.hpp"
#include "ncp/files.hpp"
#include "report/drawing.hpp"
#include "report/html.hpp"
#include "report/tools.hpp"
#include "report/viewer.hpp"

namespace ncp::report {
namespace {

using nlohmann::json;

// Values that only colour a picture; those the page prints stay exact.
constexpr int kColourDigits = 4;

std::string names_list(const std::vector<std::string>& names) {
  constexpr std::size_t kShown = 6;
  std::string out;
  for (std::size_t i = 0; i < std::min(names.size(), kShown); ++i)
    out += (i ? ", " : "") + names[i];
  return names.size() > kShown ? out + ", ..." : out;
}

json neurons_json(const Circuit& circuit) {
  std::vector<std::vector<int>> layers;
  const auto positions = layered_layout(circuit, layers);
  json out = json::array();
  for (int i = 0; i < circuit.size(); ++i) {
    const auto& n = circuit.neurons()[i];
    out.push_back({{"name", n.name},
                   {"role", to_string(n.role)},
                   {"cm", n.cm},
                   {"gleak", n.gleak},
                   {"vleak", n.vleak},
                   {"held", n.held_potential ? json(*n.held_potential) : json(nullptr)},
                   {"x", positions[i].x},
                   {"y", positions[i].y}});
  }
  return out;
}

json synapses_json(const Circuit& circuit) {
  json out = json::array();
  for (const auto& s : circuit.synapses())
    out.push_back({{"source", s.source},
                   {"target", s.target},
                   {"kind", to_string(s.kind)},
                   {"weight", s.weight},
                   {"sigma", s.is_chemical() ? json(s.sigma) : json(nullptr)}});
  return out;
}

json rows(const std::vector<std::vector<double>>& values, int digits) {
  json out = json::array();
  for (const auto& row : values) {
    json r = json::array();
    for (double v : row) r.push_back(digits > 0 ? rounded(v, digits) : v);
    out.push_back(std::move(r));
  }
  return out;
}

// The trace's potentials in the circuit's neuron order (a trace may order its columns
// otherwise).
std::vector<std::vector<double>> potentials_in_circuit_order(const Trace& trace,
                                                             const Circuit& circuit) {
  std::vector<int> columns;
  for (const auto& n : circuit.neurons())
    columns.push_back(
        static_cast<int>(std::find(trace.neuron_names.begin(), trace.neuron_names.end(), n.name) -
                         trace.neuron_names.begin()));
  std::vector<std::vector<double>> out;
  for (const auto& row : trace.potentials) {
    std::vector<double> ordered;
    for (int c : columns) ordered.push_back(row[c]);
    out.push_back(std::move(ordered));
  }
  return out;
}

// What the page draws of every policy: the task, the episode, its scene.
json episode_data(const Task& task, const Trace& trace, bool network, std::string_view title) {
  const auto env = built_in_environment(task.environment);
  return {
      {"title", title},
      {"task",
       {{"name", task.name}, {"environment", task.environment}, {"description", task.description}}},
      {"colours",
       {{"roles", kRoleColours},
        {"excitatory", kExcitatoryColour},
        {"inhibitory", kInhibitoryColour},
        {"gap_junction", kGapColour}}},
      {"observation_labels", observation_labels(task, trace.observation_size, network)},
      {"action_labels", action_labels(task, trace.action_size, network)},
      {"steps", trace.steps},
      {"observations", rows(trace.observations, 0)},
      {"actions", rows(trace.actions, 0)},
      {"rewards", trace.rewards},
      {"training_rewards", trace.training_rewards},
      {"scene", scene_data(env.get(), trace)}};
}

json circuit_page_data(const Task& task, const Circuit& circuit, const Trace& trace,
                       const Analysis* analysis, std::string_view title) {
  json data = episode_data(task, trace, false, title);
  data["policy"] = {{"kind", "circuit"}, {"description", circuit.name}};
  data["circuit"] = circuit.name;
  data["gap_junctions"] =
      task.solver.gap_junctions == GapJunctionMode::bidirectional ? "bidirectional" : "one_sided";
  data["neurons"] = neurons_json(circuit);
  data["synapses"] = synapses_json(circuit);
  data["potentials"] = rows(potentials_in_circuit_order(trace, circuit), 0);
  data["currents"] = rows(synapse_currents(trace, circuit), kColourDigits);
  data["conductances"] = rows(total_conductances(trace, circuit, task.solver.gap_junctions), 6);
  data["importance"] = analysis ? importance_data(*analysis, circuit) : json(nullptr);
  return data;
}

// A network has no wiring to draw: its hidden units stand where the neurons' traces are (an
// lstm's cells coloured apart from its outputs h), in the trace's order.
json network_page_data(const Task& task, const Trainable& network, const Trace& trace,
                       std::string_view title) {
  json data = episode_data(task, trace, true, title);
  data["policy"] = {{"kind", "network"}, {"description", network.describe()}};
  json units = json::array();
  for (const auto& name : trace.neuron_names) {
    const bool cell = name.rfind("cell", 0) == 0;
    units.push_back({{"name", name},
                     {"role", cell ? "command" : "inter"},
                     {"label", cell ? "lstm cell state" : "hidden unit"}});
  }
  data["neurons"] = std::move(units);
  data["synapses"] = json::array();
  data["potentials"] = rows(trace.potentials, 0);
  data["importance"] = nullptr;
  return data;
}

// JSON inside <script>: no '<' may open a tag, so every one becomes its JSON escape (which
// can only occur inside strings).
std::string script_safe(const std::string& json_text) {
  std::string out;
  out.reserve(json_text.size());
  for (char c : json_text) {
    if (c == '<')
      out += "\\u003c";
    else
      out += c;
  }
  return out;
}

// The template with each marker replaced by its value. Markers are found in the template
// alone, so a value that happens to contain one (a task's description) is left as it is.
std::string fill_template(std::string_view page,
                          std::vector<std::pair<std::string_view, std::string>> values) {
  std::vector<std::pair<std::size_t, std::size_t>> at;  // position in page, index in values
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto where = page.find(values[i].first);
    if (where == std::string_view::npos)
      throw Error(fmt::format("viewer/viewer.html: the template has no {} (a broken build?)",
                              values[i].first));
    at.emplace_back(where, i);
  }
  std::sort(at.begin(), at.end());
  std::string out;
  std::size_t from = 0;
  for (const auto& [where, i] : at) {
    out.append(page.substr(from, where - from));
    out += values[i].second;
    from = where + values[i].first.size();
  }
  out.append(page.substr(from));
  return out;
}

}  // namespace

void check_trace_matches(const Trace& trace, const Task& task, const Trainable& policy,
                         std::string_view source) {
  const auto absent = [](const std::vector<std::string>& names,
                         const std::vector<std::string>& in) {
    std::vector<std::string> out;
    for (const auto& name : names)
      if (std::find(in.begin(), in.end(), name) == in.end()) out.push_back(name);
    return out;
  };
  const auto policy_names = policy.activity_names();
  const std::string what = policy.is_network() ? "network" : "circuit";
  const std::string counts =
      policy.is_network()
          ? fmt::format("it has {} neuron or unit columns, the network {} hidden units",
                        trace.neuron_names.size(), policy_names.size())
          : fmt::format("it has {} neurons, the circuit {}", trace.neuron_names.size(),
                        policy_names.size());
  const auto not_in_trace = absent(policy_names, trace.neuron_names);
  const auto not_in_policy = absent(trace.neuron_names, policy_names);
  if (!not_in_trace.empty() || !not_in_policy.empty())
    throw Error(fmt::format(
        "{}: recorded with another {}: {}{}{}", source, what, counts,
        not_in_trace.empty() ? "" : "; not in the trace: " + names_list(not_in_trace),
        not_in_policy.empty() ? "" : "; not in the " + what + ": " + names_list(not_in_policy)));
  if (const auto env = built_in_environment(task.environment))
    if (trace.observation_size != env->observation_size() ||
        trace.action_size != env->action_size())
      throw Error(fmt::format(
          "{}: recorded on another task: {} observations and {} actions, but {} has {} and {}",
          source, trace.observation_size, trace.action_size, task.environment,
          env->observation_size(), env->action_size()));
}

std::string render_viewer(const Task& task, const Trainable& policy, const Trace& trace,
                          const Analysis* analysis, std::string_view title) {
  if (trace.size() == 0) throw Error("the viewer needs a trace with at least one step");
  if (policy.is_network() && analysis)
    throw Error("the importance colouring (an analysis) is for circuits, not network policies");
  const auto data = policy.is_network()
                        ? network_page_data(task, policy, trace, title)
                        : circuit_page_data(task, policy.circuit(), trace, analysis, title);
  return fill_template(
      env::embedded_text("viewer/viewer.html"),
      {{"@NCP_TITLE@", html_escape(title)},
       {"/*@NCP_STYLE@*/", std::string(env::embedded_text("viewer/viewer.css"))},
       {"@NCP_DATA@", script_safe(data.dump())},
       {"/*@NCP_SCRIPT@*/", std::string(env::embedded_text("viewer/scene.js")) + "\n" +
                                std::string(env::embedded_text("viewer/wiring.js")) + "\n" +
                                std::string(env::embedded_text("viewer/viewer.js"))}});
}

void write_viewer(const fs::path& path, const Task& task, const Trainable& policy,
                  const Trace& trace, const Analysis* analysis, std::string_view title) {
  write_text_file_atomically(path, render_viewer(task, policy, trace, analysis, title));
}

}  // namespace ncp::report
