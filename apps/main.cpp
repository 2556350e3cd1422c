#include <fmt/format.h>

#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "ncp/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "ncp: neuronal circuit policies - simulate, train and inspect small neural circuits"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "ncp 0.1.0");
  ncp::cli::Action action;
  ncp::cli::add_run_command(app, action);
  ncp::cli::add_evaluate_command(app, action);
  ncp::cli::add_simulate_command(app, action);
  ncp::cli::add_trace_command(app, action);
  ncp::cli::add_circuit_command(app, action);
  ncp::cli::add_tasks_command(app, action);
  ncp::cli::add_bench_command(app, action);
  ncp::cli::add_export_command(app, action);
  ncp::cli::add_train_command(app, action);
  ncp::cli::add_reproduce_command(app, action);
  ncp::cli::add_plot_command(app, action);
  ncp::cli::add_view_command(app, action);
  ncp::cli::add_analyze_command(app, action);
  ncp::cli::add_compare_command(app, action);
  // A usage error is one line, as every other error (CLI11's default adds a second one).
  app.failure_message([](const CLI::App* root, const CLI::Error& e) {
    std::string command = "ncp";
    for (const CLI::App* sub = root; sub;) {
      const auto parsed = sub->get_subcommands();
      sub = parsed.empty() ? nullptr : parsed.front();
      if (sub) command += " " + sub->get_name();
    }
    return fmt::format("ncp: error: {} (see `{} --help`)\n", ncp::detail::one_line(e.what()),
                       command);
  });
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
