#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "commands.hpp"
#include "ncp/error.hpp"

namespace ncp::cli {

void add_tasks_command(CLI::App& app, Action& action) {
  auto show = std::make_shared<std::string>();
  auto resolved = std::make_shared<bool>(false);
  auto* command = app.add_subcommand("tasks", "List the built-in tasks");
  auto* show_option = command->add_option("--show", *show,
                                          "Print a built-in task's TOML (a template for your own)");
  command
      ->add_flag("--resolved", *resolved,
                 "With --show: the task (also a task file) as one document, its 'base' tasks "
                 "merged in")
      ->needs(show_option);
  command->callback([show, resolved, &action] {
    action = [show, resolved] {
      if (*resolved) {
        fmt::print("{}", resolved_task_text(*show));
        return 0;
      }
      if (!show->empty()) {
        const auto text = builtin_task_text(*show);
        if (text.empty())
          throw Error(
              fmt::format("--show: no built-in task '{}' (a task file is shown with "
                          "--resolved, its base tasks merged in)",
                          *show));
        fmt::print("{}", text);
        return 0;
      }
      // Columns as wide as their longest entry, two spaces apart (an environment id of 29
      // characters once ran into the description).
      std::vector<Task> tasks;
      std::size_t name_width = 4, environment_width = 11;
      for (const auto& name : builtin_task_names()) {
        tasks.push_back(load_task(name));
        name_width = std::max(name_width, tasks.back().name.size());
        environment_width = std::max(environment_width, tasks.back().environment.size());
      }
      fmt::print("{:<{}}  {:<{}}  {}\n", "task", name_width, "environment", environment_width,
                 "description");
      for (const auto& t : tasks)
        fmt::print("{:<{}}  {:<{}}  {}\n", t.name, name_width, t.environment, environment_width,
                   t.description);
      return 0;
    };
  });
}

}  // namespace ncp::cli
