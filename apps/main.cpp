#include <fmt/format.h>

#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "ncp/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"ncp: neuronal circuit policies - simulate, train and inspect small neural circuits"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "ncp 0.1.0");
  ncp::cli::Action action;
  ncp::cli::add_run_command(app, action);
  ncp::cli::add_simulate_command(app, action);
  ncp::cli::add_trace_command(app, action);
  ncp::cli::add_circuit_command(app, action);
  ncp::cli::add_tasks_command(app, action);
  ncp::cli::add_bench_command(app, action);
  ncp::cli::add_export_command(app, action);
  ncp::cli::add_train_command(app, action);
  ncp::cli::add_reproduce_command(app, action);
  ncp::cli::add_plot_command(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return action ? action() : 0;
  } catch (const ncp::Error& e) {
    fmt::print(stderr, "ncp: error: {}\n", e.what());
  } catch (const std::exception& e) {
    fmt::print(stderr, "ncp: internal error: {}\n", e.what());
  }
  return 1;
}
