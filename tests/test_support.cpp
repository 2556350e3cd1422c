#include "test_support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "ncp/error.hpp"

namespace ncp::test {

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  path_ = std::filesystem::temp_directory_path() /
          ("ncp-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// (Not "'" + path.string() + "'": GCC 12 then reports a false -Wrestrict in std::string.)
std::string quote(const std::filesystem::path& path) {
  return std::string("'").append(path.string()).append("'");
}

int shell(const std::string& command, const std::filesystem::path& log) {
  const int status = std::system(("(" + command + ") >" + quote(log) + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

bool have_tool(const std::string& tool) {
  return std::system(("command -v " + tool + " >/dev/null 2>&1").c_str()) == 0;
}

std::string upper(std::string text) {
  for (auto& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

CommandResult run_cli(const std::string& args) {
  TempDir dir;
  const auto out = dir / "stdout", err = dir / "stderr";
  const std::string command =
      std::string(NCP_CLI) + " " + args + " </dev/null >" + out.string() + " 2>" + err.string();
  const int status = std::system(command.c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return {code, slurp(out), slurp(err)};
}

std::vector<std::string> small_settings(std::vector<std::string> extra) {
  std::vector<std::string> set{"horizon=150",
                               "objective.rollouts=6",
                               "objective.filter=3",
                               "search.eval_interval=10",
                               "search.eval_episodes=4",
                               "search.stall_limit=5",
                               "success.episodes=8",
                               "sensory[1].bound=0.05",
                               "search.method=paper"};
  set.insert(set.end(), extra.begin(), extra.end());
  return set;
}

Task small_task(std::vector<std::string> extra) {
  return load_task("mountaincar-gym", small_settings(std::move(extra)));
}

}  // namespace ncp::test
