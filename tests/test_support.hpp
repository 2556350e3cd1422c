#pragma once
// Helpers shared by the tests: paths of the reference data, temporary directories, and
// running the real `ncp` binary.
#include <filesystem>
#include <functional>
#include <string>

namespace ncp::test {

inline std::filesystem::path reference(const std::string& file) {
  return std::filesystem::path(NCP_REFERENCE_DIR) / file;
}
inline std::filesystem::path source_dir() { return NCP_SOURCE_DIR; }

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

struct CommandResult {
  int exit_code;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs `build/ncp ARGS` through the shell (args are shell words; quote them yourself).
CommandResult run_cli(const std::string& args);

}  // namespace ncp::test
