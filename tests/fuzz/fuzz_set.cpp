// `--set KEY=VALUE` overrides on a built-in task: the first byte picks the task, every further
// line is one override. Any input is either a task whose every value is finite and in range,
// or one clear line naming the option (`--set ...`) or the task.
#include <vector>

#include "task_checks.hpp"
#include "util/text.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ncp;
  static const std::vector<std::string> names = builtin_task_names();
  if (size == 0) return 0;
  const auto& name = names[data[0] % names.size()];
  std::vector<std::string> overrides;
  for (const auto line : detail::split_lines(fuzz::as_text(data + 1, size - 1)))
    overrides.emplace_back(line);
  Task task;
  try {
    task = load_task(name, overrides);
  } catch (const Error& e) {
    fuzz::check_rejection(e, {"--set ", "tasks/"});
    return 0;
  }
  fuzz::note("accepted");
  fuzz::check_task(task);
  return 0;
}
