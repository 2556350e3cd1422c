#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "ncp/circuit_io.hpp"
#include "ncp/engine.hpp"
#include "ncp/error.hpp"
#include "ncp/rollout.hpp"
#include "ncp/search.hpp"
#include "search/checkpoint.hpp"
#include "search/run_identity.hpp"
#include "search/shared_batches.hpp"

namespace ncp {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string curve_csv(const AgentState& s) {
  std::string out =
      "iteration,objective,evaluation,running_mean,elapsed_seconds,environment_steps,"
      "running_mean_return,restarts\n";
  for (const auto& p : s.curve)
    out += fmt::format("{},{},{},{},{:.3f},{},{},{}\n", p.iteration, p.objective,
                       std::isnan(p.evaluation) ? std::string() : fmt::format("{}", p.evaluation),
                       p.running_mean, p.elapsed_seconds, p.environment_steps,
                       p.running_mean_return, p.restarts);
  return out;
}

fs::path agent_dir(const fs::path& out, int agent) {
  return out / fmt::format("agent-{:02}", agent);
}

// A run may be resumed with more agents or iterations than it had (more agents: new agents
// start; more iterations: every agent goes on from its checkpoint), never with fewer.
void check_growth(const fs::path& out, const json& previous, const json& identity,
                  const std::string& key, std::vector<std::string>& keys) {
  const auto it = std::find(keys.begin(), keys.end(), key);
  if (it == keys.end() || !previous.value(key, json()).is_number_integer()) return;
  const auto before = previous[key].get<std::int64_t>();
  const auto now = identity[key].get<std::int64_t>();
  if (now < before)
    throw Error(fmt::format(
        "resume: {} has {} {}; {} would cut it short (a run can be extended, not shortened)",
        out.string(), before, key, now));
  keys.erase(it);
}

// Whether a recorded run's finished agents can go on: runs started before 2026-12-23 replaced
// a finished "restarts" agent's search state with its result.
void check_extendable(const fs::path& out, const json& previous) {
  if (previous.value("extendable", false) || previous.value("method", "") == "paper") return;
  throw Error(fmt::format(
      "resume: {} was started by an ncp from before 2026-12-23, whose finished agents kept "
      "their results in place of their search states, so its iterations cannot be extended; "
      "train anew from its best circuit instead ({})",
      out.string(), (out / "best.ncp").string()));
}

// Keeps the finished shorter run's summary and best policy under names that give its size.
void keep_earlier_results(const fs::path& out, const json& previous) {
  const auto tag = fmt::format("-{}-agents-{}-iterations", previous.value("agents", 0),
                               previous.value("iterations", 0));
  std::error_code ec;
  for (const std::string name : {"summary.json", "best.ncp", "best.json"}) {
    const fs::path file = out / name;
    if (!fs::exists(file, ec)) continue;
    const auto kept = out / (file.stem().string() + tag + file.extension().string());
    fs::rename(file, kept, ec);
    if (ec)
      throw Error(
          fmt::format("{}: cannot rename to {}: {}", file.string(), kept.string(), ec.message()));
  }
}

// The identity, and what is recorded beside it (not compared on resume): the task's overrides,
// for a resume without the command (read_recorded_run), whether the run's finished agents can
// go on, and the sizes it had before it grew.
json record_run(const fs::path& out, json identity, const Task& task, const json& history,
                bool extendable) {
  identity["overrides"] = task.overrides;
  identity["extendable"] = extendable;
  if (!history.empty()) identity["extensions"] = history;
  write_text_file_atomically(out / "run.json", identity.dump(2) + "\n");
  return identity;
}

// Returns the run file's record (as rewritten when the run grows).
json resume_directory(const fs::path& out, const json& identity, const Task& task) {
  const auto run_file = out / "run.json";
  json previous;
  try {
    previous = detail::with_settings_of_older_runs(json::parse(read_text_file(run_file)));
  } catch (const json::exception& e) {
    throw Error(fmt::format("{}: not a valid run file: {}", run_file.string(), e.what()));
  }
  auto keys = detail::differing_keys(previous, identity);
  const std::size_t before_growth = keys.size();
  for (const std::string key : {"agents", "iterations"})
    check_growth(out, previous, identity, key, keys);
  if (!keys.empty()) {
    const auto value_of = [](const json& j, const std::string& key) {
      if (key == "initial_circuit" || key == "initial_network") return std::string("...");
      const auto& settings = j.value("settings", json::object());
      return (j.contains(key) ? j[key] : settings.value(key, json())).dump();
    };
    std::string list;
    for (const auto& key : keys)
      list += fmt::format("{}{} ({} then, {} now)", list.empty() ? "" : ", ", key,
                          value_of(previous, key), value_of(identity, key));
    throw Error(
        fmt::format("resume: {} was started with different settings: {}", out.string(), list));
  }
  if (keys.size() == before_growth) return previous;  // the same run
  if (identity["iterations"] != previous["iterations"]) check_extendable(out, previous);
  keep_earlier_results(out, previous);
  auto history = previous.value("extensions", json::array());
  history.push_back({{"agents", previous["agents"]}, {"iterations", previous["iterations"]}});
  return record_run(out, identity, task, history, previous.value("extendable", false));
}

// The run file's record of the run in `out`: a new one, or the one resumed.
json prepare_directory(const fs::path& out, const json& identity, const Task& task, bool resume) {
  std::error_code ec;
  if (fs::exists(out / "run.json", ec)) {
    if (!resume)
      throw Error(fmt::format("{} holds another run: resume it, or train into another directory",
                              out.string()));
    return resume_directory(out, identity, task);
  }
  if (resume) throw Error(fmt::format("resume: {} holds no run to resume", out.string()));
  fs::create_directories(out, ec);
  if (ec) throw Error(fmt::format("{}: cannot create directory: {}", out.string(), ec.message()));
  return record_run(out, identity, task, json::array(), true);
}

// The iterations of the run that the recorded one extended last, or -1.
int extended_from(const json& run) {
  const auto history = run.value("extensions", json::array());
  if (!history.is_array() || history.empty() || !history.back().is_object()) return -1;
  return history.back().value("iterations", -1);
}

// Where an agent's policy goes: circuit.ncp, or network.json for a network.
std::string policy_file(const Trainable& policy, int agent) {
  return fmt::format("agent-{:02}/{}", agent, policy.is_network() ? "network.json" : "circuit.ncp");
}

void save_agent(const fs::path& out, const AgentState& s, const Trainable& policy) {
  const auto dir = agent_dir(out, s.agent);
  std::error_code ec;
  fs::create_directories(dir, ec);
  write_text_file_atomically(dir / "checkpoint.json", detail::format_checkpoint(s));
  write_text_file_atomically(dir / "curve.csv", curve_csv(s));
  save_trainable(policy, out / policy_file(policy, s.agent));
}

void validate(const Task& task, int agents, int iterations) {
  if (agents < 1) throw Error(fmt::format("agents must be at least 1, got {}", agents));
  if (iterations < 0) throw Error(fmt::format("iterations must be at least 0, got {}", iterations));
  if (task.objective.filter > task.objective.rollouts || task.objective.filter < 1)
    throw Error(fmt::format("objective filter k = {} must be between 1 and N = {}",
                            task.objective.filter, task.objective.rollouts));
}

fs::path checkpoint_file(const TrainOptions& o, int agent) {
  return agent_dir(o.out_dir, agent) / "checkpoint.json";
}

std::optional<std::string> read_checkpoint(const TrainOptions& o, int agent, const fs::path& file) {
  if (o.checkpoint_source) return o.checkpoint_source(agent, file);
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  return read_text_file(file);
}

// With at least as many agents as threads the agents keep every thread busy, and each
// estimate runs as one SIMD batch on its agent's thread (splitting 20 rollouts over two
// batches would leave lanes empty). With fewer agents the estimates use the idle threads.
RolloutRunner default_runner(int agents) {
  if (agents < available_threads()) return {};
  return
      [](const Evaluator& evaluator, std::span<const std::uint64_t> seeds, int,
         const RejectionBound& bound) { return evaluator.episodes(seeds, best_isa(), 1, bound); };
}

// The structure a checkpoint's parameters fill in: the circuit with the task's projection.
Trainable searched_structure(const Task& task, const Trainable& initial,
                             const EnvironmentFactory& env) {
  if (initial.is_network()) return initial;
  return with_task_projection(task, initial.circuit(), env()->sizes());
}

// A resumed run's checkpoints, read and parsed once before any agent runs (so a corrupt one
// stops the run before any work, and the progress display can show every agent from the
// start); an agent without a checkpoint starts afresh.
std::vector<std::optional<AgentState>> read_resumed_states(const Task& task,
                                                           const Trainable& initial,
                                                           const TrainOptions& o,
                                                           const EnvironmentFactory& env,
                                                           int agents, int iterations) {
  std::vector<std::optional<AgentState>> states(static_cast<std::size_t>(agents));
  if (!o.resume) return states;
  const Trainable structure = searched_structure(task, initial, env);
  for (int a = 0; a < agents; ++a) {
    const auto file = checkpoint_file(o, a);
    if (const auto checkpoint = read_checkpoint(o, a, file))
      states[a] =
          detail::parse_checkpoint(*checkpoint, file.string(), task, structure, a, iterations);
  }
  return states;
}

std::unique_ptr<RandomSearchAgent> load_or_start(
    const Task& task, const Trainable& initial, const TrainOptions& o,
    const EnvironmentFactory& env, const RolloutRunner& runner,
    const std::shared_ptr<EnvironmentPool>& environments, int agent,
    const std::optional<AgentState>& resumed) {
  if (!resumed)
    return std::make_unique<RandomSearchAgent>(task, initial, env, o.seed, agent, runner,
                                               environments);
  try {
    return std::make_unique<RandomSearchAgent>(task, initial, env, o.seed, *resumed, runner,
                                               environments);
  } catch (const Error& e) {
    throw Error(
        fmt::format("{}: corrupt checkpoint: {}", checkpoint_file(o, agent).string(), e.what()));
  }
}

std::optional<MeanStd> mean_std_or_none(const std::vector<double>& v) {
  if (v.empty()) return std::nullopt;
  const auto s = summarize(v);
  return MeanStd{s.mean, s.std};
}

// Success rate, the best agent and Table 2's statistics over the successful agents.
void summarize_ensemble(TrainResult& result) {
  std::vector<double> finals, averages, objectives;
  for (const auto& r : result.agents) {
    if (r.success) {
      finals.push_back(r.final_mean);
      averages.push_back(r.average_over_training);
      objectives.push_back(r.average_objective_over_training);
    }
    if (r.final_mean > result.agents[result.best_agent].final_mean) result.best_agent = r.agent;
  }
  result.success_rate =
      static_cast<double>(finals.size()) / static_cast<double>(result.agents.size());
  result.final_return = mean_std_or_none(finals);
  result.average_over_training = mean_std_or_none(averages);
  result.average_objective_over_training = mean_std_or_none(objectives);
}

json to_json(const std::optional<MeanStd>& v) {
  return v ? json{{"mean", v->mean}, {"std", v->std}} : json();
}

json index_or_null(std::int64_t v) {
  return v >= 0 ? json(v) : json();
}

json summary_json(const Task& task, const TrainOptions& o, int iterations,
                  const TrainResult& result) {
  json per_agent = json::array();
  for (const auto& r : result.agents)
    per_agent.push_back(
        {{"agent", r.agent},
         {"final_mean", r.final_mean},
         {"final_std", r.final_std},
         {"final_episodes", task.success.episodes},
         {"final_seed", r.final_seed},
         {"final_return", task.success.on_environment_return ? "environment" : "training"},
         {"average_over_training", r.average_over_training},
         {"average_objective_over_training", r.average_objective_over_training},
         {"success", r.success},
         {"trap", r.trap ? json(*r.trap) : json()},
         {"iterations", r.iterations},
         {"stopped_solved", r.stopped_solved},
         {"restarts", r.restarts},
         {"confirmations", r.confirmations},
         {"environment_steps", r.environment_steps},
         {"objective_estimates", r.estimates},
         {"rejected_early", r.rejected_early},
         {"first_success_iteration", index_or_null(r.first_success_iteration)},
         {"first_success_environment_steps", index_or_null(r.first_success_steps)},
         {"restart_withheld_iteration", index_or_null(r.restart_withheld_iteration)},
         {r.policy.is_network() ? "network" : "circuit", policy_file(r.policy, r.agent)}});
  const auto successful = std::count_if(result.agents.begin(), result.agents.end(),
                                        [](const AgentResult& r) { return r.success; });
  const auto& best = result.agents[result.best_agent].policy;
  return {{"task", task.name},
          {"method", to_string(task.search.method)},
          {"policy", best.is_network() ? to_string(best.network().spec()) : "circuit"},
          {"parameters", best.parameters().size()},
          {"seed", o.seed},
          {"agents", result.agents.size()},
          {"iterations", iterations},
          {"success_threshold", task.success.threshold},
          {"success_rate", result.success_rate},
          {"successful_agents", successful},
          {"final_return", to_json(result.final_return)},
          {"average_return_over_training", to_json(result.average_over_training)},
          {"average_objective_over_training", to_json(result.average_objective_over_training)},
          {"best_agent", result.best_agent},
          {"per_agent", per_agent}};
}

// The agent's most recent fresh evaluation (NaN before the first).
double last_evaluation(const AgentState& s) {
  for (auto it = s.curve.rbegin(); it != s.curve.rend(); ++it)
    if (!std::isnan(it->evaluation)) return it->evaluation;
  return std::nan("");
}

// Whether the agent has spent its budget or stopped solved (search.stop_when_solved).
bool done(const AgentState& s, int iterations) {
  return s.iteration >= iterations || s.stopped_solved;
}

// What the agent's search did, into its result: its answer once it is done, else where its
// search stands.
void record_training(const RandomSearchAgent& agent, int iterations, AgentResult& r) {
  const auto& s = agent.state();
  r.policy = done(s, iterations) ? agent.result() : agent.policy();
  r.stopped_solved = s.stopped_solved;
  r.iterations = s.iteration;
  r.environment_steps = s.environment_steps;
  r.training_seconds = s.elapsed_seconds;
  r.restarts = s.restarts;
  r.confirmations = s.confirmations;
  r.estimates = s.estimates;
  r.rejected_early = s.rejected_early;
  r.first_success_iteration = s.first_success_iteration;
  r.first_success_steps = s.first_success_steps;
  r.restart_withheld_iteration = s.restart_withheld_iteration;
  const auto estimates = static_cast<double>(std::max<std::uint64_t>(1, s.estimates));
  r.average_over_training = s.return_sum / estimates;
  r.average_objective_over_training = s.estimate_sum / estimates;
}

// The success criterion's fresh episodes of a finished agent, and the trap it fell in.
void record_final_evaluation(const Task& task, RandomSearchAgent& agent, AgentResult& r) {
  r.final_mean =
      agent.evaluate_result(task.success.episodes, RandomSearchAgent::kFinalSalt, &r.final_std);
  r.final_seed = agent.evaluation_seed(RandomSearchAgent::kFinalSalt);
  r.success = r.final_mean >= task.success.threshold;
  if (const auto* trap = r.success ? nullptr : find_trap(task.success, r.final_mean))
    r.trap = trap->meaning;
}

// A resumed run's agents wait for a thread in turn: show where each stands (finished, stopped
// solved, or halfway) from the start, not only once a thread reaches it.
void report_resumed_agents(const std::vector<std::optional<AgentState>>& resumed, int iterations,
                           const ProgressCallback& progress) {
  if (!progress) return;
  for (const auto& s : resumed)
    if (s)
      progress({s->agent, s->iteration, iterations, s->objective, last_evaluation(*s), s->restarts,
                s->stopped_solved, true});
}

}  // namespace

double TrainResult::complete_estimates() const {
  std::uint64_t estimates = 0, stopped = 0;
  for (const auto& a : agents) {
    estimates += a.estimates;
    stopped += a.rejected_early;
  }
  return estimates == 0 ? 1.0
                        : static_cast<double>(estimates - stopped) / static_cast<double>(estimates);
}

TrainResult train(const Task& task, const Trainable& initial, const TrainOptions& o,
                  const ProgressCallback& progress) {
  const int agents = o.agents > 0 ? o.agents : task.search.agents;
  const int iterations = o.iterations >= 0 ? o.iterations : task.search.iterations;
  validate(task, agents, iterations);
  const EnvironmentFactory env =
      o.environment ? o.environment : environment_factory(task.environment);
  {  // mapping errors before any work
    const auto probe = env();
    if (initial.is_network())
      NetworkPolicy(task, initial.network(), probe->sizes());
    else
      make_interface(task, with_task_projection(task, initial.circuit(), probe->sizes()),
                     probe->sizes());
  }
  const bool keep = !o.out_dir.empty() && o.write_outputs;
  TrainResult result;
  if (keep)
    result.extended_from = extended_from(prepare_directory(
        o.out_dir, detail::run_identity(task, initial, o, agents, iterations), task, o.resume));

  // The agents' budget is the run's (restarts leave no run without time to show progress).
  Task budgeted = task;
  budgeted.search.iterations = iterations;
  result.agents.resize(agents);
  std::atomic<bool> interrupted{false};
  const int checkpoint_every = std::max(1, task.search.eval_interval);
  std::unique_ptr<detail::SharedBatches> shared;  // the agents' rollouts in shared batches
  if (const int threads = available_threads();
      detail::shares_batches(task, initial, o, agents, threads, best_isa()))
    shared = std::make_unique<detail::SharedBatches>(agents, threads, best_isa(),
                                                     task.search_objective().rollouts);
  // Agents whose lanes share batches share their environments too: a lane then keeps its
  // environment from one agent's episode to another's.
  const auto environments = shared ? std::make_shared<EnvironmentPool>(env) : nullptr;
  const RolloutRunner runner = o.runner ? o.runner
                               : shared ? shared->runner()
                                        : default_runner(agents);
  std::vector<std::optional<AgentState>> resumed =
      read_resumed_states(budgeted, initial, o, env, agents, iterations);
  report_resumed_agents(resumed, iterations, progress);
  const AgentScheduler schedule =
      o.schedule_agents ? o.schedule_agents
      : shared          ? shared->scheduler()
               : [](int n, const std::function<void(int)>& body) { tbb::parallel_for(0, n, body); };
  schedule(agents, [&](int a) {
    result.agents[a].agent = a;
    if (o.stop && o.stop->load()) {  // not started yet: leave it to --resume, no wasted work
      interrupted = true;
      // A resumed agent's result still says where it stands (a stop can come from the reports
      // of the agents' checkpoints, before any agent ran).
      if (resumed[a])
        record_training(
            *load_or_start(budgeted, initial, o, env, runner, environments, a, resumed[a]),
            iterations, result.agents[a]);
      return;
    }
    const auto agent =
        load_or_start(budgeted, initial, o, env, runner, environments, a, resumed[a]);
    resumed[a].reset();  // the agent holds its own copy now
    if (shared) agent->use_clock([&shared, a] { return shared->seconds(a); });
    const auto report = [&] {
      if (!progress) return;
      const auto& s = agent->state();
      progress({a, s.iteration, iterations, s.objective, last_evaluation(s), s.restarts,
                s.stopped_solved});
    };
    report();
    while (!done(agent->state(), iterations)) {
      if (o.stop && o.stop->load()) {
        interrupted = true;
        break;
      }
      agent->iterate();
      if (agent->state().iteration % checkpoint_every == 0 && keep)
        save_agent(o.out_dir, agent->state(), agent->policy());
      report();
    }
    auto& r = result.agents[a];
    record_training(*agent, iterations, r);
    if (keep) save_agent(o.out_dir, agent->state(), r.policy);
    if (done(agent->state(), iterations)) record_final_evaluation(task, *agent, r);
  });
  result.interrupted = interrupted;
  if (result.interrupted) return result;

  summarize_ensemble(result);
  if (keep) {
    write_text_file_atomically(o.out_dir / "summary.json",
                               summary_json(task, o, iterations, result).dump(2) + "\n");
    const auto& best = result.agents[result.best_agent].policy;
    save_trainable(best, o.out_dir / (best.is_network() ? "best.json" : "best.ncp"));
  }
  return result;
}

}  // namespace ncp
