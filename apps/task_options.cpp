// What several commands share: the TASK/--circuit/--set options, --threads, the stop on signals.
#include <fmt/format.h>

#include <csignal>
#include <ctime>
#include "commands.hpp"

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"

namespace ncp::cli {

void TaskOptions::add_to(CLI::App& command, bool task_required) {
  command.add_option("task", task, "Built-in task name (see `ncp tasks`) or a task TOML file")
      ->required(task_required);
  command.add_option(
      "--circuit", circuit,
      "Circuit file (.ncp or original .bnn), built-in name, or 'trained' (ncp's own "
      "trained circuit of the task); default: the task's. ncp run, trace, export and train "
      "also take a network file (ncp train --policy)");
  command
      .add_option("--set", overrides,
                  "Override a task key before loading, e.g. --set model.sensory_saturation=true")
      ->type_name("KEY=VALUE");
}

Task TaskOptions::load_task() const {
  return ncp::load_task(task, overrides);
}

namespace {

bool names_network_file(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec) && is_network_text(read_text_file(path));
}

}  // namespace

Circuit TaskOptions::load_circuit(const Task& t) const {
  if (names_network_file(circuit))
    throw Error(
        fmt::format("--circuit {}: a network policy, not a circuit; this command reads "
                    "circuits only (ncp run, trace, view, export and train take networks)",
                    circuit));
  return load_circuit_for_task(t, circuit);
}

Trainable TaskOptions::load_policy(const Task& t) const {
  if (names_network_file(circuit)) return load_network(circuit);
  return load_circuit_for_task(t, circuit);
}

namespace {

// The one piece of process-wide state: a signal handler can reach nothing else.
std::atomic<bool> g_stop_requested{false};
extern "C" void request_stop(int) {
  g_stop_requested = true;
}

}  // namespace

std::string timestamped_run_dir(const std::string& name) {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &local);
  return fmt::format("runs/{}-{}", name, stamp);
}

const std::atomic<bool>* stop_on_signals() {
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  return &g_stop_requested;
}

void ThreadOption::add_to(CLI::App& command) {
  command.add_option("--threads", threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 4096));
}

std::unique_ptr<tbb::global_control> ThreadOption::apply() const {
  if (threads == 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               threads);
}

}  // namespace ncp::cli
