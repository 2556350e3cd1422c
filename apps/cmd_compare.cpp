// `ncp compare` (issue #18): the task's circuit, generated circuits and baseline networks
// trained under one budget, one run directory each, and the table that compares them.
#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>

#include "commands.hpp"
#include "ncp/distributed.hpp"
#include "ncp/error.hpp"
#include "ncp/report.hpp"

namespace ncp::cli {
namespace {

struct CompareCliOptions {
  TaskOptions task;
  std::string policies{report::kDefaultPolicies};
  int agents = 0;
  int iterations = -1;
  std::string method;  // empty: the task's
  std::uint64_t seed = 1;
  ThreadOption threads;
  std::string out;
  bool resume = false;
};

int compare_command(CompareCliOptions o) {
  if (distributed::launched_by_mpi())
    throw Error("ncp compare runs in one process: start it without mpirun");
  report::ComparisonOptions options;
  options.policies = report::parse_policy_list(o.policies);  // bad items before any work
  const auto limit = o.threads.apply();
  if (!o.method.empty()) o.task.overrides.push_back("search.method=" + o.method);
  const Task task = o.task.load_task();
  if (o.out.empty()) {
    o.out = timestamped_run_dir("compare-" + task.name);
    fmt::print("writing the comparison to {}\n", o.out);
  }
  options.agents = o.agents;
  options.iterations = o.iterations;
  options.seed = o.seed;
  options.out_dir = o.out;
  options.resume = o.resume;
  options.stop = stop_on_signals();
  const auto comparison = report::compare_policies(task, options, [](const std::string& line) {
    fmt::print("{}\n", line);
    std::fflush(stdout);
  });
  if (comparison.interrupted) {
    fmt::print(stderr,
               "ncp: interrupted; the finished policies and the checkpoints in {} are kept: "
               "continue with the same command and --out {} --resume\n",
               o.out, o.out);
    return 130;
  }
  const auto files = report::write_comparison(report::Tools::find(), comparison, o.out);
  for (const auto& note : files.notes) fmt::print(stderr, "ncp: warning: {}\n", note);
  fmt::print("\n{}\n", report::comparison_markdown(comparison));
  for (const auto& file : files.written) fmt::print("{}\n", file.string());
  return 0;
}

}  // namespace

void add_compare_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<CompareCliOptions>();
  auto* command = app.add_subcommand(
      "compare",
      "Train the task's circuit, generated circuits and baseline networks under one budget and "
      "compare them (docs/training.md, \"Comparing with baseline networks\")");
  command
      ->add_option("task", o->task.task, "Built-in task name (see `ncp tasks`) or a task TOML file")
      ->required();
  command
      ->add_option("--policies", o->policies,
                   "Comma-separated policies: circuit (the task's), circuit:NAME (built-in, "
                   "'trained' or a file), circuit:random, circuit:ncp, mlp, mlp:H[,H...], lstm:H")
      ->capture_default_str();
  command->add_option("--agents", o->agents, "Agents per policy (default: the task's)")
      ->check(CLI::Range(1, 100000));
  command->add_option("--iterations", o->iterations, "Iterations per agent (default: the task's)")
      ->check(CLI::Range(0, 100000000));
  command
      ->add_option("--method", o->method,
                   "Search method of every policy: restarts (the default) or paper")
      ->check(CLI::IsMember({"restarts", "paper"}));
  command->add_option("--seed", o->seed, "Seed of every run (and of the generated circuits)");
  o->threads.add_to(*command);
  command->add_option("--out", o->out,
                      "Directory of the comparison, one run directory per policy (default: "
                      "runs/compare-TASK-DATE-TIME)");
  command->add_flag("--resume", o->resume,
                    "Continue the runs in --out (a policy not started yet starts afresh)");
  command
      ->add_option("--set", o->task.overrides,
                   "Override a task key before loading, e.g. --set horizon=200")
      ->type_name("KEY=VALUE");
  command->callback([o, &action] {
    if (o->resume && o->out.empty()) throw CLI::ValidationError("--resume", "needs --out DIR");
    action = [o] { return compare_command(*o); };
  });
}

}  // namespace ncp::cli
