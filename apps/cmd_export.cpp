#include <fmt/format.h>

#include <functional>
#include <memory>

#include "commands.hpp"
#include "ncp/environment.hpp"
#include "ncp/export.hpp"
#include "ncp/task.hpp"
#include "ncp/trainable.hpp"

namespace ncp::cli {
namespace {

struct ExportCommandOptions {
  TaskOptions task;
  std::string out;
  std::string name;  // empty: from the task name
  std::string compiler = "cc -std=c99 -O2";
};

using Generator = std::function<ExportedController(const ExportOptions&)>;

// The code generator of the policy --circuit names: a circuit or a network file. Generation
// may run twice (the second time with the measured stack in the header).
Generator policy_generator(const Task& task, const Trainable& policy) {
  const VectorSizes sizes = make_environment(task.environment)->sizes();
  if (policy.is_network())
    return [task, network = policy.network(), sizes](const ExportOptions& options) {
      return export_network_c(network, task, sizes, options);
    };
  const Interface interface = make_interface(task, policy.circuit(), sizes);
  const auto model =
      std::make_shared<const Model>(policy.circuit(), interface.clamped_neurons(), task.solver);
  return [interface, model](const ExportOptions& options) {
    return export_c(*model, interface, options);
  };
}

void print_summary(const Task& task, const Trainable& policy, const ExportedController& code,
                   const ExportOptions& options) {
  fmt::print("policy: {}\n", policy.describe());
  fmt::print("per step: {}\n", to_string(code.per_step));
  if (!policy.is_network() && task.warmup_step)
    fmt::print("warm-up (first step after reset) adds: {}\n", to_string(code.warmup));
  fmt::print("state: {} bytes (sizeof({}_state) with 32-bit float and int), no heap\n",
             code.state_bytes, code.name);
  if (options.stack)
    fmt::print("stack of {}_step: {} bytes{} (measured with `{} -fstack-usage`)\n", code.name,
               options.stack->bytes, options.stack->bounded ? "" : ", dynamic frame",
               options.stack->compiler);
}

int export_controller(const ExportCommandOptions& o) {
  const Task task = o.task.load_task();
  const Trainable policy = o.task.load_policy(task);
  const Generator generate = policy_generator(task, policy);
  ExportOptions options;
  options.name = o.name.empty() ? default_export_name(task.name) : o.name;
  options.warmup_step = !policy.is_network() && task.warmup_step;  // a network has none
  options.circuit_source = o.task.circuit.empty() ? task.circuit : o.task.circuit;
  options.task_name = task.name;
  options.environment = task.environment;
  auto code = generate(options);
  // Measure the stack on the generated code, then write the figure into the header.
  if (o.compiler != "none") {
    std::string diagnostics;
    options.stack = measure_step_stack(code, o.compiler, diagnostics);
    if (options.stack)
      code = generate(options);
    else
      fmt::print(stderr, "ncp: warning: stack use not measured: {}\n", diagnostics);
  }
  const auto [header, source] = write_exported(code, o.out);
  fmt::print("wrote {} and {}\n", header.string(), source.string());
  print_summary(task, policy, code, options);
  return 0;
}

}  // namespace

void add_export_command(CLI::App& app, Action& action) {
  auto options = std::make_shared<ExportCommandOptions>();
  auto* command = app.add_subcommand(
      "export",
      "Write a circuit or network policy as dependency-free C99 for real-time controllers");
  options->task.add_to(*command);
  command->add_option("--out", options->out, "Directory for NAME.h and NAME.c")->required();
  command->add_option("--name", options->name,
                      "C identifier prefixing the API (default: the task name, e.g. "
                      "mountaincar_gym)");
  command
      ->add_option("--cc", options->compiler,
                   "Compiler command to measure the step's stack use with -fstack-usage "
                   "(your target's cross compiler and flags; 'none' to skip)")
      ->capture_default_str();
  command->callback(
      [options, &action] { action = [options] { return export_controller(*options); }; });
}

}  // namespace ncp::cli
