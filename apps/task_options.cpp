// What several commands share: the TASK/--circuit/--set options and --threads.
#include "commands.hpp"
#include "ncp/circuit_io.hpp"

namespace ncp::cli {

void TaskOptions::add_to(CLI::App& command) {
  command.add_option("task", task, "Built-in task name (see `ncp tasks`) or a task TOML file")
      ->required();
  command.add_option("--circuit", circuit,
                     "Circuit file (.ncp or original .bnn), built-in name, or 'trained' (ncp's own "
                     "trained circuit of the task); default: the task's");
  command
      .add_option("--set", overrides,
                  "Override a task key before loading, e.g. --set model.sensory_saturation=true")
      ->type_name("KEY=VALUE");
}

Task TaskOptions::load_task() const {
  return ncp::load_task(task, overrides);
}

Circuit TaskOptions::load_circuit(const Task& t) const {
  return load_circuit_for_task(t, circuit);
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
