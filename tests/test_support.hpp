#pragma once
// Helpers shared by the tests (unit/, cli/, training/): paths of the reference data,
// temporary directories, running the real `ncp` binary, small tasks and test environments.
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "ncp/environment.hpp"
#include "ncp/task.hpp"

namespace ncp::test {

inline std::filesystem::path reference(const std::string& file) {
  return std::filesystem::path(NCP_REFERENCE_DIR) / file;
}
inline std::filesystem::path source_dir() {
  return NCP_SOURCE_DIR;
}

// A fresh directory under the system temp dir, removed when the object goes.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// The message of the ncp::Error that `f` throws, or "no error".
std::string error_of(const std::function<void()>& f);

void write_file(const std::filesystem::path& path, const std::string& text);
// A file's bytes ("" when it cannot be read).
std::string slurp(const std::filesystem::path& path);

struct CommandResult {
  int exit_code;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs `build/ncp ARGS` through the shell (args are shell words; quote them yourself).
CommandResult run_cli(const std::string& args);

// A path as one single-quoted shell word.
std::string quote(const std::filesystem::path& path);
// Runs a shell command with stdout and stderr into `log`; its exit code (128: no exit).
int shell(const std::string& command, const std::filesystem::path& log);
// Whether a program is on the PATH.
bool have_tool(const std::string& tool);
std::string upper(std::string text);

// A small budget on the real mountain car: short episodes, few rollouts; Algorithm 1 exactly.
// `extra` settings (KEY=VALUE, as `--set` takes them) are appended to these.
Task small_task(std::vector<std::string> extra = {});
// Those settings (for a task written like mountaincar-gym), then `extra`.
std::vector<std::string> small_settings(std::vector<std::string> extra = {});

// A test environment of mountain car's shape (2 observations and 1 action, each in [-1, 1]),
// without a time limit of its own; tests write reset() and step().
class MountainCarShaped : public Environment {
 public:
  explicit MountainCarShaped(std::string_view name) : name_(name) {}
  std::string_view name() const override { return name_; }
  int observation_size() const override { return 2; }
  int action_size() const override { return 1; }
  std::vector<Bounds> observation_bounds() const override { return {{-1, 1}, {-1, 1}}; }
  std::vector<Bounds> action_bounds() const override { return {{-1, 1}}; }
  int time_limit() const override { return 0; }

 private:
  std::string_view name_;
};

}  // namespace ncp::test
