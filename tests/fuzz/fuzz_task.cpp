// The task TOML reader (docs/task-format.md): any input is either a task whose every value is
// finite and in its documented range, or one clear line naming the input.
#include "task_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ncp;
  Task task;
  try {
    task = parse_task(fuzz::as_text(data, size), "fuzz.toml");
  } catch (const Error& e) {
    // A key a built-in base gave (`base = "parking"`, as tasks/parking-4dof.toml) names the
    // base's file.
    fuzz::check_rejection(e, {"fuzz.toml:", "fuzz.toml: ", "tasks/"});
    return 0;
  }
  fuzz::note("accepted");
  fuzz::check_task(task);
  return 0;
}
