#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "ncp/error.hpp"

namespace ncp::cli {

void add_tasks_command(CLI::App& app, Action& action) {
  auto show = std::make_shared<std::string>();
  auto* command = app.add_subcommand("tasks", "List the built-in tasks");
  command->add_option("--show", *show, "Print a built-in task's TOML (a template for your own)");
  command->callback([show, &action] {
    action = [show] {
      if (!show->empty()) {
        const auto text = builtin_task_text(*show);
        if (text.empty()) throw Error(fmt::format("--show: no built-in task '{}'", *show));
        fmt::print("{}", text);
        return 0;
      }
      for (const auto& name : builtin_task_names()) {
        const Task t = load_task(name);
        fmt::print("{:<20} {:<28} {}\n", t.name, t.environment, t.description);
      }
      return 0;
    };
  });
}

}  // namespace ncp::cli
