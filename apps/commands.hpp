#pragma once
// The `ncp` subcommands. Each registers its options on the CLI11 app and runs when chosen.
#include <tbb/global_control.h>
#include <CLI/CLI.hpp>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/task.hpp"
#include "ncp/trainable.hpp"

namespace ncp::cli {

using Action = std::function<int()>;

// Options every task-based command shares: TASK, --circuit, --set.
struct TaskOptions {
  std::string task;
  std::string circuit;  // empty: the task's own
  std::vector<std::string> overrides;
  // `task_required` false: TASK may be left out (ncp train --resume takes the run's).
  void add_to(CLI::App& command, bool task_required = true);
  Task load_task() const;
  // Throws ncp::Error when --circuit names a network file: the command needs a circuit.
  Circuit load_circuit(const Task& task) const;
  // A circuit, or the network in a network file (`ncp run`, `ncp train`).
  Trainable load_policy(const Task& task) const;
};

// --threads N: at most N worker threads while the command runs (0: every core).
struct ThreadOption {
  int threads = 0;
  void add_to(CLI::App& command);
  // The limit, held for as long as the returned object lives (none for 0).
  std::unique_ptr<tbb::global_control> apply() const;
};

// runs/NAME-YYYYmmdd-HHMMSS: the default --out of a training command, so that a long run is
// never kept only in memory.
std::string timestamped_run_dir(const std::string& name);

// From now on SIGINT and SIGTERM set the returned flag (and do nothing else): a training
// command passes it as TrainOptions::stop, so that Ctrl-C ends with consistent checkpoints.
const std::atomic<bool>* stop_on_signals();

void add_run_command(CLI::App& app, Action& action);
void add_evaluate_command(CLI::App& app, Action& action);
void add_simulate_command(CLI::App& app, Action& action);
void add_trace_command(CLI::App& app, Action& action);
void add_circuit_command(CLI::App& app, Action& action);
void add_tasks_command(CLI::App& app, Action& action);
void add_bench_command(CLI::App& app, Action& action);
void add_export_command(CLI::App& app, Action& action);
void add_train_command(CLI::App& app, Action& action);
void add_reproduce_command(CLI::App& app, Action& action);
void add_plot_command(CLI::App& app, Action& action);
void add_view_command(CLI::App& app, Action& action);
void add_analyze_command(CLI::App& app, Action& action);
void add_compare_command(CLI::App& app, Action& action);

}  // namespace ncp::cli
