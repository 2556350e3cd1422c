// `ncp compare` (issue #18): circuits and baseline networks trained under one budget, and the
// table and learning curves that put them side by side.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "ncp/circuit_io.hpp"
#include "ncp/engine.hpp"
#include "ncp/error.hpp"
#include "ncp/generate.hpp"
#include "report/tools.hpp"

namespace ncp::report {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr std::string_view kAccepted =
    "accepted: circuit (the task's), circuit:NAME (a built-in circuit, 'trained' or a circuit "
    "file), circuit:random, circuit:ncp, mlp, mlp:H[,H...], lstm:H";

// Seconds with about three significant digits: a tiny test run and a day-long one alike.
std::string seconds_text(double seconds) {
  return fmt::format("{:.{}f}", seconds, seconds < 10 ? 2 : seconds < 100 ? 1 : 0);
}

// "12 agents x 50000 iterations".
std::string budget_text(const Comparison& c) {
  return fmt::format("{} agent{} x {} iteration{}", c.agents, c.agents == 1 ? "" : "s",
                     c.iterations, c.iterations == 1 ? "" : "s");
}

[[noreturn]] void bad_item(std::string_view item, std::string_view why) {
  throw Error(fmt::format("--policies: item '{}': {}; {}", item, why, kAccepted));
}

// A size ("32"), which continues the mlp item before it rather than starting one.
bool looks_like_size(std::string_view token) {
  const unsigned char c = static_cast<unsigned char>(token.front());
  return std::isdigit(c) || c == '-' || c == '+';
}

// The items' texts: the list split at commas, a size joined to the mlp:H before it.
std::vector<std::string> split_items(std::string_view text) {
  std::vector<std::string> items;
  bool continues_mlp = false;
  for (;;) {
    const auto comma = text.find(',');
    const auto token = text.substr(0, comma);
    if (token.empty()) bad_item(token, "an empty item");
    if (!looks_like_size(token)) {
      items.emplace_back(token);
      continues_mlp = token.starts_with("mlp:");
    } else if (continues_mlp) {
      items.back() += fmt::format(",{}", token);
    } else {
      bad_item(token, "a size with no mlp:H before it (an lstm takes one size)");
    }
    if (comma == std::string_view::npos) return items;
    text.remove_prefix(comma + 1);
  }
}

// The run directory's name: one path component, whatever a circuit file's path holds.
std::string label_of(std::string_view text) {
  std::string label(text);
  for (char& c : label)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') c = '-';
  return label;
}

PolicyItem classify(std::string text) {
  PolicyItem item;
  item.text = text;
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  if (kind == "circuit") {
    const std::string name = colon == std::string::npos ? "" : text.substr(colon + 1);
    if (colon != std::string::npos && name.empty()) bad_item(text, "no circuit after 'circuit:'");
    item.source = name.empty()       ? PolicyItem::Source::task_circuit
                  : name == "random" ? PolicyItem::Source::random_circuit
                  : name == "ncp"    ? PolicyItem::Source::ncp_wiring
                                     : PolicyItem::Source::named_circuit;
    item.circuit = name;
    item.label = label_of(text);
  } else if (kind == "mlp" || kind == "lstm") {
    item.source = PolicyItem::Source::network;
    try {
      item.network = parse_network_spec(text);
    } catch (const Error& e) {  // it says what a network spec may be
      throw Error(fmt::format("--policies: item '{}': {}", text, e.what()));
    }
    item.label = label_of(to_string(item.network));  // mlp:08 and mlp:8 are one network
  } else {
    bad_item(text, "not a policy");
  }
  return item;
}

}  // namespace

std::vector<PolicyItem> parse_policy_list(std::string_view text) {
  if (text.empty()) throw Error(fmt::format("--policies: no policy given; {}", kAccepted));
  std::vector<PolicyItem> items;
  for (auto& token : split_items(text)) {
    auto item = classify(std::move(token));
    for (const auto& other : items)
      if (other.label == item.label)
        throw Error(fmt::format("--policies: '{}' and '{}' are the same policy (run directory {})",
                                other.text, item.text, item.label));
    items.push_back(std::move(item));
  }
  return items;
}

namespace {

std::string_view kind_of(const PolicyItem& item) {
  if (item.source != PolicyItem::Source::network) return "circuit";
  return item.network.kind == NetworkKind::lstm ? "lstm" : "mlp";
}

// One generated circuit per policy, from the run's seed: its agents differ in their search only.
Trainable initial_policy(const Task& task, const PolicyItem& item, std::uint64_t seed,
                         VectorSizes sizes) {
  switch (item.source) {
    case PolicyItem::Source::task_circuit:
      return load_circuit_for_task(task, "");
    case PolicyItem::Source::named_circuit:
      return load_circuit_for_task(task, item.circuit);
    case PolicyItem::Source::random_circuit:
      return generate_random_circuit({}, seed);
    case PolicyItem::Source::ncp_wiring:
      return generate_ncp_wiring({}, seed);
    case PolicyItem::Source::network:
      break;
  }
  return make_network(task, item.network, sizes);
}

// Every policy made and mapped onto the task, as train() would, before any training: a bad
// item fails now, not after hours of training the ones before it.
std::vector<Trainable> prepare(const Task& task, const ComparisonOptions& o) {
  const VectorSizes sizes = make_environment(task.environment)->sizes();
  std::vector<Trainable> policies;
  for (const auto& item : o.policies) {
    try {
      policies.push_back(initial_policy(task, item, o.seed, sizes));
      if (policies.back().is_network())
        NetworkPolicy(task, policies.back().network(), sizes);
      else
        make_interface(task, with_task_projection(task, policies.back().circuit(), sizes), sizes);
    } catch (const Error& e) {
      throw Error(fmt::format("--policies item '{}': {}", item.text, e.what()));
    }
    std::error_code ec;
    const auto dir = o.out_dir / item.label;
    if (!o.resume && fs::exists(dir / "run.json", ec))
      throw Error(
          fmt::format("{}: {} holds another run: continue it with --resume, or compare "
                      "into another directory",
                      item.label, dir.string()));
  }
  return policies;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2;
}

MeanStd mean_std(const std::vector<double>& values) {
  const auto s = summarize(values);
  return {s.mean, s.std};
}

// The observations of one episode of `policy` (seed 1), flattened.
std::vector<double> episode_observations(const Evaluator& evaluator) {
  std::vector<double> observations;
  evaluator.episode(1, [&observations](const StepRecord& r) {
    observations.insert(observations.end(), r.observation.begin(), r.observation.end());
  });
  return observations;
}

// Median over 5 repetitions of ns per step, each repeating the episode's steps for >= 0.2 s.
template <class Stepper>
double nanoseconds_per_step(Stepper& policy, std::span<const double> observations,
                            VectorSizes sizes) {
  const auto width = static_cast<std::size_t>(sizes.observation);
  const std::size_t steps = observations.size() / width;
  std::vector<double> action(static_cast<std::size_t>(sizes.action)), samples;
  double sink = 0;
  for (int repetition = 0; repetition < 5; ++repetition) {
    const auto start = Clock::now();
    double elapsed = 0;
    long passes = 0;
    do {
      policy.reset();
      for (std::size_t s = 0; s < steps; ++s)
        policy.step(observations.subspan(s * width, width), action);
      if (!action.empty()) sink += action[0];
      ++passes;
      elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    } while (elapsed < 0.2);
    samples.push_back(elapsed * 1e9 / static_cast<double>(passes) / static_cast<double>(steps));
  }
  // The actions must look used, or the steps could be optimised away (Google Benchmark's
  // DoNotOptimize idiom, without a global to write them to).
  asm volatile("" : : "g"(sink) : "memory");
  return median(samples);
}

// What a control step of the trained policy costs, stepped as an episode steps it.
std::optional<double> step_nanoseconds(const Task& task, const Trainable& policy) {
  const Evaluator evaluator(task, policy);
  const auto observations = episode_observations(evaluator);
  if (observations.empty()) return std::nullopt;
  if (policy.is_network()) {
    NetworkPolicy network(task, policy.network(), evaluator.sizes());
    return nanoseconds_per_step(network, observations, evaluator.sizes());
  }
  const CompiledCircuit compiled(evaluator.circuit(), evaluator.interface().clamped_neurons(),
                                 task.solver);
  RealtimePolicy circuit(compiled, evaluator.interface(), best_isa(), task.warmup_step);
  return nanoseconds_per_step(circuit, observations, evaluator.sizes());
}

ComparisonRow make_row(const PolicyItem& item, const TrainResult& r, double wall_seconds) {
  ComparisonRow row;
  row.label = item.label;
  row.policy = item.text;
  row.kind = kind_of(item);
  row.parameters = r.agents.at(static_cast<std::size_t>(r.best_agent)).policy.parameters().size();
  row.agents = static_cast<int>(r.agents.size());
  std::vector<double> finals, averages, first_steps;
  for (const auto& a : r.agents) {
    row.successful += a.success ? 1 : 0;
    finals.push_back(a.final_mean);
    averages.push_back(a.average_over_training);
    if (a.first_success_steps >= 0)
      first_steps.push_back(static_cast<double>(a.first_success_steps));
    row.training_seconds += a.training_seconds;
  }
  row.complete_estimates = r.complete_estimates();
  row.final_return = mean_std(finals);
  row.average_over_training = mean_std(averages);
  row.final_return_successful = r.final_return;
  row.reached_threshold = static_cast<int>(first_steps.size());
  if (!first_steps.empty()) row.first_success_steps = median(first_steps);
  row.wall_seconds = wall_seconds;
  return row;
}

// One policy's run; nullopt when it was interrupted.
std::optional<ComparisonRow> run_policy(const Task& task, const ComparisonOptions& o,
                                        const PolicyItem& item, const Trainable& initial) {
  TrainOptions t;
  t.agents = o.agents;
  t.iterations = o.iterations;
  t.seed = o.seed;
  t.out_dir = o.out_dir / item.label;
  std::error_code ec;
  // A policy an interrupted comparison never reached has no run yet: it starts afresh.
  t.resume = o.resume && fs::exists(t.out_dir / "run.json", ec);
  t.stop = o.stop;
  const auto start = Clock::now();
  TrainResult result;
  try {
    result = train(task, initial, t);
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", item.label, e.what()));
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  if (result.interrupted) return std::nullopt;
  auto row = make_row(item, result, wall);
  row.step_nanoseconds =
      step_nanoseconds(task, result.agents.at(static_cast<std::size_t>(result.best_agent)).policy);
  return row;
}

}  // namespace

Comparison compare_policies(const Task& task, const ComparisonOptions& o,
                            const std::function<void(const std::string&)>& log) {
  Comparison c;
  c.task = task.name;
  c.method = to_string(task.search.method);
  c.seed = o.seed;
  c.agents = o.agents > 0 ? o.agents : task.search.agents;
  c.iterations = o.iterations >= 0 ? o.iterations : task.search.iterations;
  c.success_threshold = task.success.threshold;
  const auto initial = prepare(task, o);
  const std::size_t n = o.policies.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& item = o.policies[i];
    if (o.stop && o.stop->load()) c.interrupted = true;
    if (c.interrupted) return c;
    log(fmt::format("[{}/{}] {}: {}, {} into {}", i + 1, n, item.label, initial[i].describe(),
                    budget_text(c), (o.out_dir / item.label).string()));
    auto row = run_policy(task, o, item, initial[i]);
    c.interrupted = !row;
    if (!row) continue;
    log(fmt::format("[{}/{}] {}: {}/{} solved, {} s wall", i + 1, n, item.label, row->successful,
                    row->agents, seconds_text(row->wall_seconds)));
    c.rows.push_back(std::move(*row));
  }
  return c;
}

namespace {

std::string number(double v) {
  return fmt::format("{}", v);
}

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\n") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

template <class T>
std::string csv_or_empty(const std::optional<T>& v) {
  return v ? number(static_cast<double>(*v)) : std::string();
}

std::string comparison_csv(const Comparison& c) {
  std::string csv =
      "label,policy,kind,parameters,agents,successful_agents,final_mean,final_std,"
      "final_successful_mean,final_successful_std,average_over_training_mean,"
      "average_over_training_std,first_success_steps_median,agents_reaching_threshold,"
      "training_seconds,wall_seconds,step_nanoseconds\n";
  for (const auto& r : c.rows) {
    const auto& s = r.final_return_successful;
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_field(r.label),
                       csv_field(r.policy), r.kind, r.parameters, r.agents, r.successful,
                       number(r.final_return.mean), number(r.final_return.std),
                       s ? number(s->mean) : "", s ? number(s->std) : "",
                       number(r.average_over_training.mean), number(r.average_over_training.std),
                       csv_or_empty(r.first_success_steps), r.reached_threshold,
                       number(r.training_seconds), number(r.wall_seconds),
                       csv_or_empty(r.step_nanoseconds));
  }
  return csv;
}

json to_json(const MeanStd& v) {
  return {{"mean", v.mean}, {"std", v.std}};
}

template <class T>
json json_or_null(const std::optional<T>& v) {
  return v ? json(*v) : json();
}

json comparison_json(const Comparison& c) {
  json rows = json::array();
  for (const auto& r : c.rows)
    rows.push_back({{"label", r.label},
                    {"policy", r.policy},
                    {"kind", r.kind},
                    {"parameters", r.parameters},
                    {"agents", r.agents},
                    {"successful_agents", r.successful},
                    {"final_return", to_json(r.final_return)},
                    {"final_return_successful",
                     r.final_return_successful ? to_json(*r.final_return_successful) : json()},
                    {"average_return_over_training", to_json(r.average_over_training)},
                    {"complete_estimates_share", r.complete_estimates},
                    {"first_success_steps_median", json_or_null(r.first_success_steps)},
                    {"agents_reaching_threshold", r.reached_threshold},
                    {"training_seconds", r.training_seconds},
                    {"wall_seconds", r.wall_seconds},
                    {"step_nanoseconds", json_or_null(r.step_nanoseconds)}});
  return {{"task", c.task},
          {"method", c.method},
          {"seed", c.seed},
          {"agents", c.agents},
          {"iterations", c.iterations},
          {"success_threshold", c.success_threshold},
          {"policies", rows}};
}

std::string plus_minus(const MeanStd& v) {
  return fmt::format("{:.2f} ± {:.2f}", v.mean, v.std);
}

// 2400000 -> "2.4e6"; below 10,000 the integer.
std::string steps_text(double steps) {
  if (steps < 1e4) return fmt::format("{:.0f}", steps);
  int exponent = static_cast<int>(std::floor(std::log10(steps)));
  double mantissa = std::round(steps / std::pow(10.0, exponent) * 10) / 10;
  if (mantissa >= 10) {
    mantissa /= 10;
    ++exponent;
  }
  return fmt::format("{:.1f}e{}", mantissa, exponent);
}

std::string markdown_row(const ComparisonRow& r) {
  const auto& s = r.final_return_successful;
  return fmt::format(
      "| {} | {} | {}/{} | {} | {} | {} | {} | {} | {} | {} |\n", r.label, r.parameters,
      r.successful, r.agents, plus_minus(r.final_return), s ? plus_minus(*s) : "-",
      plus_minus(r.average_over_training),
      r.first_success_steps
          ? fmt::format("{} ({})", steps_text(*r.first_success_steps), r.reached_threshold)
          : "never",
      seconds_text(r.training_seconds), seconds_text(r.wall_seconds),
      r.step_nanoseconds ? fmt::format("{:.0f}", *r.step_nanoseconds) : "-");
}

}  // namespace

std::string comparison_markdown(const Comparison& c) {
  std::string md = fmt::format(
      "# {}: policies compared\n\nmethod {}, seed {}, {} per policy; solved: final return >= {} "
      "(docs/training.md, \"Comparing with baseline networks\")\n\n",
      c.task, c.method, c.seed, budget_text(c), c.success_threshold);
  md +=
      "| policy | parameters | solved | final return, all agents | final return, solved agents "
      "| average return over training | environment steps to first success (agents) | search "
      "time [s] | wall time [s] | ns per control step |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : c.rows) md += markdown_row(r);
  std::vector<std::string> shares;
  for (const auto& r : c.rows)
    if (r.complete_estimates < 1)
      shares.push_back(fmt::format("{} {:.0f}%", r.label, 100 * r.complete_estimates));
  if (!shares.empty())
    md += fmt::format(
        "\nThe averages over training are over the objective estimates that ran to the end "
        "(early rejection stopped the others): {}.\n",
        fmt::join(shares, ", "));
  return md;
}

ComparisonFiles write_comparison(const Tools& tools, const Comparison& c, const fs::path& dir) {
  ComparisonFiles files;
  const auto write = [&](const std::string& name, const std::string& text) {
    write_text_file_atomically(dir / name, text);
    files.written.push_back(dir / name);
  };
  write("comparison.csv", comparison_csv(c));
  write("comparison.json", comparison_json(c).dump(2) + "\n");
  write("comparison.md", comparison_markdown(c));
  std::vector<std::string> labels;
  std::vector<EnsembleCurve> curves;
  for (const auto& r : c.rows) {
    labels.push_back(r.label);
    curves.push_back(read_ensemble_curve(dir / r.label));
  }
  files.written.push_back(dir / "curves.csv");
  try {
    const auto figure = plot_comparison(
        tools, labels, curves,
        fmt::format("{}: evaluations during training (median, min-max over {} agents)", c.task,
                    c.agents),
        dir / "curves");
    files.written.push_back(figure.png);
    files.written.push_back(figure.svg);
  } catch (const Error& e) {
    files.notes.push_back(fmt::format("curves.png and curves.svg not drawn: {}", e.what()));
  }
  return files;
}

namespace {

constexpr std::string_view kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                         "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"};

std::string csv_value(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : std::string();
}

// Columns iteration, then LABEL_median, LABEL_min, LABEL_max per policy, on the union of the
// policies' iterations (empty where one has no evaluation).
std::string curves_csv(const std::vector<std::string>& labels,
                       const std::vector<EnsembleCurve>& curves) {
  std::string csv = "iteration";
  for (const auto& l : labels) csv += fmt::format(",{0}_median,{0}_min,{0}_max", l);
  csv += '\n';
  std::vector<int> iterations;
  for (const auto& c : curves)
    iterations.insert(iterations.end(), c.iterations.begin(), c.iterations.end());
  std::sort(iterations.begin(), iterations.end());
  iterations.erase(std::unique(iterations.begin(), iterations.end()), iterations.end());
  for (const int iteration : iterations) {
    csv += fmt::format("{}", iteration);
    for (const auto& c : curves) {
      const auto it = std::find(c.iterations.begin(), c.iterations.end(), iteration);
      const auto i = static_cast<std::size_t>(it - c.iterations.begin());
      csv += it == c.iterations.end() ? std::string(",,,")
                                      : fmt::format(",{},{},{}", csv_value(c.median[i]),
                                                    csv_value(c.min[i]), csv_value(c.max[i]));
    }
    csv += '\n';
  }
  return csv;
}

}  // namespace

Figure plot_comparison(const Tools& tools, const std::vector<std::string>& labels,
                       const std::vector<EnsembleCurve>& curves, std::string_view title,
                       const fs::path& stem) {
  write_text_file_atomically(fs::path(stem).concat(".csv"), curves_csv(labels, curves));
  if (std::all_of(curves.begin(), curves.end(),
                  [](const EnsembleCurve& c) { return c.iterations.empty(); }))
    throw Error("no evaluations to draw: fewer iterations than search.eval_interval");
  const auto data = gnuplot_string(stem.filename().string() + ".csv");
  std::string bands, lines;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const auto colour = kColours[i % std::size(kColours)];
    const std::size_t column = 2 + 3 * i;  // the median; min and max follow
    bands += fmt::format(
        "{} skip 1 using 1:{}:{} with filledcurves fc rgb '{}' fs transparent solid 0.15 "
        "noborder notitle, \\\n     ",
        i ? "''" : data, column + 1, column + 2, colour);
    lines += fmt::format(
        "{}'' skip 1 using 1:{} with linespoints lw 2 pt 7 ps 0.5 lc rgb '{}' "
        "title {}",
        i ? ", \\\n     " : "", column, colour, gnuplot_text(labels[i]));
  }
  const std::string body = fmt::format(
      "reset\nset datafile separator ','\nset title {}\nset xlabel 'iteration'\n"
      "set ylabel 'return (mean of fresh evaluation episodes)'\nset grid\nset key bottom right\n"
      "set autoscale yfix\nset offsets 0, 0, graph 0.05, graph 0.05\nplot {}{}\n",
      gnuplot_text(title), bands, lines);
  return draw_figure(tools, stem, body, 900, 520);
}

}  // namespace ncp::report
