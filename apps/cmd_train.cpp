#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <ctime>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "commands.hpp"
#include "ncp/distributed.hpp"
#include "ncp/error.hpp"
#include "ncp/report.hpp"
#include "ncp/search.hpp"

namespace ncp::cli {
namespace {

struct TrainCliOptions {
  TaskOptions task;
  int agents = 0;
  int iterations = -1;
  ThreadOption threads;
  std::uint64_t seed = 1;
  bool seed_given = false;
  std::string out;
  bool resume = false;
  std::string method;             // empty: the task's (search.method; default "restarts")
  bool stop_when_solved = false;  // --stop-when-solved: search.stop_when_solved = true
  std::string policy;  // empty or "circuit": the circuit; else a network (parse_network_spec)
  std::string lane_sharing = "auto";
};

// What to train: the task's circuit (or --circuit's, which may be a network file), or a fresh
// network of --policy's shape.
Trainable initial_policy(const TrainCliOptions& o, const Task& task) {
  if (o.policy.empty() || o.policy == "circuit") return o.task.load_policy(task);
  if (!o.task.circuit.empty())
    throw Error(
        fmt::format("--policy {} trains a new network: drop --circuit {} (or give "
                    "--policy circuit)",
                    o.policy, o.task.circuit));
  NetworkSpec spec;
  try {
    spec = parse_network_spec(o.policy);
  } catch (const Error& e) {
    throw Error(fmt::format("--policy: {}", e.what()));
  }
  return make_network(task, spec, make_environment(task.environment)->sizes());
}

// What to train, with what seed and size: from the command line, or, for `--resume` without
// TASK, from the run's own record with the command line's options on top.
struct TrainingJob {
  Task task;
  Trainable policy;
  std::uint64_t seed = 1;
  int agents = 0, iterations = 0;
  std::string announcement;  // what a resume without TASK continues, for the leader to print
};

TrainingJob job_from_command(const TrainCliOptions& o) {
  TrainingJob job{o.task.load_task(), {}, o.seed, o.agents, o.iterations, {}};
  job.policy = initial_policy(o, job.task);
  if (job.agents <= 0) job.agents = job.task.search.agents;
  if (job.iterations < 0) job.iterations = job.task.search.iterations;
  return job;
}

TrainingJob job_from_record(const TrainCliOptions& o) {
  if (!o.task.circuit.empty() || !o.policy.empty())
    throw Error(fmt::format(
        "--resume without TASK continues the run in {} with its own circuit: drop {}, or give "
        "the run's whole command",
        o.out, o.task.circuit.empty() ? "--policy" : "--circuit"));
  auto recorded = read_recorded_run(o.out);
  auto overrides = recorded.overrides;
  overrides.insert(overrides.end(), o.task.overrides.begin(), o.task.overrides.end());
  TrainingJob job{load_task(recorded.task_source, overrides),
                  recorded.initial,
                  o.seed_given ? o.seed : recorded.seed,
                  o.agents > 0 ? o.agents : recorded.agents,
                  o.iterations >= 0 ? o.iterations : recorded.iterations,
                  {}};
  std::string settings;
  for (const auto& s : recorded.overrides) settings += " --set " + s;
  job.announcement = fmt::format(
      "resuming {}: task {} with the run's {}, seed {}, {} agents, {} iterations{}{}\n", o.out,
      recorded.task_source, recorded.initial.is_network() ? "network" : "circuit", job.seed,
      job.agents, job.iterations, settings.empty() ? "" : ", settings", settings);
  return job;
}

// Shows each agent's progress: a live table on a terminal, periodic lines otherwise.
class ProgressDisplay {
 public:
  // `may_stop`: agents stop once solved (search.stop_when_solved), so the ETA, which assumes
  // every budget is spent, is an upper bound.
  ProgressDisplay(int agents, int iterations, bool terminal, bool may_stop)
      : rows_(agents),
        terminal_(terminal),
        eta_label_(may_stop ? "ETA at most" : "ETA"),
        start_(std::chrono::steady_clock::now()) {
    for (auto& row : rows_) row.iterations = iterations;
    worker_ = std::thread([this] { loop(); });
  }
  ~ProgressDisplay() { finish(false); }  // on an error: no table after its message

  void update(const Progress& p) {
    auto& row = rows_[p.agent];
    if (row.first < 0) row.first = p.iteration;  // where a resumed agent started this session
    row.iteration = p.iteration;
    row.iterations = p.iterations;
    row.objective = p.objective;
    row.evaluation = p.last_evaluation;
    row.stopped = p.stopped_solved;
    row.queued = p.queued;
  }

  void finish(bool draw_last = true) {
    {
      std::lock_guard lock(mutex_);
      if (done_) return;
      done_ = true;
    }
    wake_.notify_all();
    worker_.join();
    if (draw_last) draw();
  }

 private:
  struct Row {
    std::atomic<int> first{-1}, iteration{0}, iterations{0};
    std::atomic<bool> stopped{false};  // solved before its budget (search.stop_when_solved)
    std::atomic<bool> queued{false};   // resumed, its thread not there yet
    std::atomic<double> objective{std::nan("")}, evaluation{std::nan("")};
  };

  void loop() {
    const auto period = terminal_ ? std::chrono::milliseconds(500) : std::chrono::seconds(15);
    std::unique_lock lock(mutex_);
    while (!wake_.wait_for(lock, period, [this] { return done_; })) draw();
  }

  void draw() {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    // Agents that have not started yet count with all their iterations still to do.
    long done = 0, total = 0, this_session = 0, remaining = 0;
    for (const auto& r : rows_) {
      done += r.iteration;
      total += r.stopped ? r.iteration : r.iterations;
      remaining += r.stopped ? 0 : r.iterations - r.iteration;
      if (r.first >= 0) this_session += r.iteration - r.first;
    }
    // Every agent stopped solved at iteration 0 (a start circuit that solves): all done.
    const double fraction = total > 0 ? static_cast<double>(done) / static_cast<double>(total)
                            : remaining == 0 ? 1
                                             : 0;
    const std::string eta = this_session > 0 && remaining > 0
                                ? format_seconds(elapsed * static_cast<double>(remaining) /
                                                 static_cast<double>(this_session))
                                : "-";
    std::string text;
    if (terminal_ && drawn_lines_ > 0) text += fmt::format("\x1b[{}F", drawn_lines_);
    text += fmt::format("{}elapsed {}  {} {}  ({:.1f}%)\n", terminal_ ? "\x1b[2K" : "",
                        format_seconds(elapsed), eta_label_, eta, 100 * fraction);
    if (terminal_ || rows_.size() <= 16) {
      for (std::size_t a = 0; a < rows_.size(); ++a) {
        const auto& r = rows_[a];
        if (r.first < 0) {
          text += fmt::format("{}  agent {:>2}  queued: starts when a thread is free\n",
                              terminal_ ? "\x1b[2K" : "", a);
          continue;
        }
        text += fmt::format(
            "{}  agent {:>2}  iteration {:>7}/{:<7}  objective {:>10.3f}  last eval {:>10.3f}{}\n",
            terminal_ ? "\x1b[2K" : "", a, r.iteration.load(), r.iterations.load(),
            r.objective.load(), r.evaluation.load(),
            r.stopped                                ? "  solved, stopped"
            : r.queued && r.iteration < r.iterations ? "  queued"
                                                     : "");
      }
    }
    drawn_lines_ = 1 + static_cast<int>(rows_.size());
    std::fputs(text.c_str(), stdout);
    std::fflush(stdout);
  }

  static std::string format_seconds(double s) {
    const long t = std::lround(s);
    return fmt::format("{}:{:02}:{:02}", t / 3600, (t / 60) % 60, t % 60);
  }

  std::vector<Row> rows_;
  bool terminal_;
  const char* eta_label_;
  std::chrono::steady_clock::time_point start_;
  int drawn_lines_ = 0;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread worker_;
};

void print_summary(const Task& task, const TrainResult& r, const std::string& out) {
  fmt::print("\n{}: {} agents, method {}, policy {}\n", task.name, r.agents.size(),
             to_string(task.search.method), r.agents.at(r.best_agent).policy.describe());
  for (const auto& a : r.agents) {
    const std::string restarts =
        a.restarts > 0 ? fmt::format("  {} restart{}", a.restarts, a.restarts == 1 ? "" : "s")
                       : std::string();
    const std::string stopped =
        a.stopped_solved ? fmt::format("  (stopped at iteration {})", a.iterations) : "";
    fmt::print("  agent {:>2}: final {:10.3f} +- {:8.3f}  average over training {:10.3f}  {}{}{}\n",
               a.agent, a.final_mean, a.final_std, a.average_over_training,
               a.success ? "solved" : "not solved", restarts, stopped);
    if (a.trap) fmt::print("            stuck in {}\n", *a.trap);
    if (r.extended_from >= 0 && a.restart_withheld_iteration >= 0 &&
        a.restart_withheld_iteration < r.extended_from && a.iterations > r.extended_from)
      fmt::print(
          "            kept its run going at iteration {} instead of restarting, as the budget "
          "of {} iterations was ending: a run started with {} would have restarted there\n",
          a.restart_withheld_iteration, r.extended_from, a.iterations);
  }
  fmt::print("success rate {:.0f}% (threshold {})\n", 100 * r.success_rate, task.success.threshold);
  if (r.final_return && r.average_over_training)
    fmt::print(
        "successful agents: final return {:.2f} +- {:.2f}, average return over training "
        "{:.2f} +- {:.2f}\n",
        r.final_return->mean, r.final_return->std, r.average_over_training->mean,
        r.average_over_training->std);
  if (r.complete_estimates() < 1)
    fmt::print(
        "averages over training are over the {:.0f}% of objective estimates that ran to the end "
        "(early rejection stopped the others; --method paper averages every estimate, as Table "
        "2)\n",
        100 * r.complete_estimates());
  if (!out.empty())
    fmt::print("results in {}/ (summary.json, {} = agent {})\n", out,
               r.agents.at(r.best_agent).policy.is_network() ? "best.json" : "best.ncp",
               r.best_agent);
}

// OUT/view.html: the best agent's episode (seed 1) in the browser (docs/viewer.md). A
// convenience: a page that cannot be written is a warning, never a failed run.
void write_best_view(const Task& task, const TrainResult& r, const std::string& out) {
  const auto page = std::filesystem::path(out) / "view.html";
  try {
    const auto& best = r.agents.at(r.best_agent).policy;
    report::write_viewer(page, task, best, report::record_trace(task, best, 1), nullptr,
                         fmt::format("{}: agent {} ({}), seed 1", task.name, r.best_agent,
                                     best.is_network() ? "best.json" : "best.ncp"));
    fmt::print("the best agent's episode: {}\n", page.string());
  } catch (const std::exception& e) {
    fmt::print(stderr, "ncp: warning: {} not written: {}\n", page.string(), e.what());
  }
}

// Builds without MPI cannot take part in an MPI job; started by mpirun they would run R
// unaware copies of the whole training writing to the same directory.
#if defined(NCP_WITH_MPI)
using Session = distributed::Session;
#else
struct Session {
  int rank() const { return 0; }
};
#endif

int train_command(TrainCliOptions& o, const Session* session) {
  const auto limit = o.threads.apply();
  if (!o.method.empty()) o.task.overrides.push_back("search.method=" + o.method);
  if (o.stop_when_solved) o.task.overrides.push_back("search.stop_when_solved=true");
  const TrainingJob job = o.task.task.empty() ? job_from_record(o) : job_from_command(o);
  const Task& task = job.task;
  if (o.out.empty()) {
    // Ranks could disagree on a time-stamped name.
    if (session) throw Error("--out DIR is required when training under mpirun");
    o.out = timestamped_run_dir(task.name);
    fmt::print("writing the run to {}\n", o.out);
  }
  TrainOptions options;
  options.agents = job.agents;
  options.iterations = job.iterations;
  options.seed = job.seed;
  options.out_dir = o.out;
  options.resume = o.resume;
  options.lane_sharing = o.lane_sharing == "on"    ? LaneSharing::always
                         : o.lane_sharing == "off" ? LaneSharing::never
                                                   : LaneSharing::automatic;
  const int agents = job.agents;
#if defined(NCP_WITH_MPI)
  // Under MPI a stop must not be seen by one process sooner than by another (their agents
  // would wait on each other), so signals end the job at once; the checkpoints stay intact.
  std::optional<distributed::Cluster> cluster;
  if (session) cluster.emplace(*session, agents).configure(options);
#endif
  if (!session) {
    options.stop = stop_on_signals();
  }
  const bool leader = !session || session->rank() == 0;  // the one process that reports
  if (leader) fmt::print("{}", job.announcement);
  std::optional<ProgressDisplay> display;
  // Open MPI hands its processes a pseudo-terminal for their output even when mpirun's own
  // output goes to a file, so under mpirun the plain periodic lines, never the live table.
  const bool terminal = !session && ::isatty(STDOUT_FILENO) != 0;
  if (leader) display.emplace(agents, job.iterations, terminal, task.search.stop_when_solved);
  const auto result = train(task, job.policy, options, [&display](const Progress& p) {
    if (display) display->update(p);
  });
  if (!leader) return 0;
  display->finish();
  if (result.interrupted) {
    fmt::print(stderr,
               "ncp: interrupted; the checkpoint in {0} is consistent: continue with "
               "ncp train --out {0} --resume\n",
               o.out);
    return 130;
  }
  print_summary(task, result, o.out);
  if (!result.agents.empty()) write_best_view(task, result, o.out);
#if defined(NCP_WITH_MPI)
  if (cluster) {
    const auto t = cluster->traffic();
    fmt::print(
        "distributed over {} processes: this one ran {} episodes, {} exchanges, sent {} "
        "bytes, received {} bytes\n",
        session->size(), t.episodes_run, t.exchanges, t.bytes_sent, t.bytes_received);
  }
#endif
  return 0;
}

int train_command(TrainCliOptions o) {
  if (!distributed::launched_by_mpi()) return train_command(o, nullptr);
#if defined(NCP_WITH_MPI)
  distributed::Session session;
  try {
    return train_command(o, &session);
  } catch (const std::exception& e) {
    // Peers would wait for this process's results for ever: end them all.
    if (session.size() > 1) session.abort(e.what());
    throw;
  }
#else
  throw Error(
      "ncp train was started by an MPI launcher, but this ncp was built without MPI: "
      "install libopenmpi-dev openmpi-bin and configure with -DNCP_WITH_MPI=ON "
      "(docs/distributed.md)");
#endif
}

}  // namespace

void add_train_command(CLI::App& app, Action& action) {
  auto options = std::make_shared<TrainCliOptions>();
  auto* command = app.add_subcommand("train", "Train an ensemble of circuits by random search");
  options->task.add_to(*command, false);
  command
      ->add_option("--agents", options->agents,
                   "Independently seeded agents (default: the task's, 12)")
      ->check(CLI::Range(1, 100000));
  command
      ->add_option("--iterations", options->iterations,
                   "Iterations per agent (default: the task's)")
      ->check(CLI::Range(0, 100000000));
  options->threads.add_to(*command);
  auto* seed = command->add_option("--seed", options->seed, "Seed of the run (default 1)");
  command->add_option("--out", options->out,
                      "Directory for circuits, curves, checkpoints, summary (default: "
                      "runs/TASK-DATE-TIME)");
  command->add_flag("--resume", options->resume,
                    "Continue the run in --out (without TASK: as it was started; with a larger "
                    "--iterations or --agents: extend it)");
  command
      ->add_option("--method", options->method,
                   "Search method: restarts (the default: neutral moves, restarts of stalled "
                   "runs, the best evaluated circuit kept) or paper (Algorithm 1 exactly as the "
                   "original code; what ncp reproduce uses)")
      ->check(CLI::IsMember({"restarts", "paper"}));
  command->add_flag("--stop-when-solved", options->stop_when_solved,
                    "Stop each agent as soon as it is solved (an evaluation at the success "
                    "threshold, confirmed on more episodes and by its final evaluation) instead of "
                    "running its whole budget (search.stop_when_solved; method restarts)");
  command->add_option("--policy", options->policy,
                      "What to train: circuit (the default: the task's circuit, or --circuit's), "
                      "or a baseline network: mlp:H[,H...] (tanh hidden layers, linear output), "
                      "mlp (linear), lstm:H (docs/training.md, \"Baseline networks\")");
  command
      ->add_option("--lane-sharing", options->lane_sharing,
                   "Whether the agents' rollouts share SIMD blocks: auto (the default: as the "
                   "task's search.lane_sharing says, else when an estimate's rollouts fill at "
                   "most half a block, as parking's one), on, off; the results are the same "
                   "(docs/performance.md)")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  command->footer(
#if defined(NCP_WITH_MPI)
      "Distributed: mpirun -n R ncp train ... spreads the rollouts over R processes (machines) "
      "with results bit-identical to one process (docs/distributed.md)."
#else
      "Distributed training over MPI is not built in: install libopenmpi-dev openmpi-bin and "
      "configure with -DNCP_WITH_MPI=ON (docs/distributed.md)."
#endif
  );
  command->callback([options, seed, &action] {
    if (options->resume && options->out.empty())
      throw CLI::ValidationError("--resume", "needs --out DIR");
    if (!options->resume && options->task.task.empty())
      throw CLI::ValidationError("task",
                                 "TASK is required (or --out DIR --resume to continue a run)");
    options->seed_given = seed->count() > 0;
    action = [options] { return train_command(*options); };
  });
}

}  // namespace ncp::cli
