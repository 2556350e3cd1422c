// The external drawing tools (gnuplot, ffmpeg): finding them and running them without a shell.
#include "report/tools.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "util/text.hpp"

extern char** environ;

namespace ncp::report {
namespace {

fs::path find_on_path(std::string_view program) {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  for (const auto dir : detail::split(path, ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(std::string(dir)) / std::string(program);
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

// The last few lines of a tool's error output, for the message.
std::string tail_of(const fs::path& log) {
  std::error_code ec;
  if (!fs::exists(log, ec)) return {};
  const auto text = read_text_file(log);
  const auto lines = detail::split_lines(text);
  std::string out;
  const std::size_t first = lines.size() > 6 ? lines.size() - 6 : 0;
  for (std::size_t i = first; i < lines.size(); ++i)
    if (!detail::trim(lines[i]).empty()) out += fmt::format("\n  {}", lines[i]);
  return out;
}

}  // namespace

Tools Tools::find() {
  return {find_on_path("gnuplot"), find_on_path("ffmpeg")};
}

void Tools::require_gnuplot() const {
  if (gnuplot.empty())
    throw Error(
        "drawing pictures needs gnuplot, which is not on PATH: install the Debian package "
        "gnuplot-nox (apt-get install gnuplot-nox, or scripts/install-deps.sh)");
}

void run_tool(const fs::path& program, const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv_text{program.string()};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0)
    throw Error(fmt::format("cannot start {}: {}", program.string(), std::strerror(spawned)));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw Error(fmt::format("waiting for {} failed", program.string()));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Error(fmt::format("{} failed (see {}):{}", program.filename().string(), log.string(),
                            tail_of(log)));
  std::error_code ignored;  // a log of a run that said nothing is clutter beside the figure
  if (fs::file_size(log, ignored) == 0) fs::remove(log, ignored);
}

std::string gnuplot_string(const fs::path& path) {
  std::string out = "'";
  for (char c : path.string()) {
    if (c == '\'') out += '\'';  // a quote inside single quotes is written twice
    out += c;
  }
  return out + "'";
}

std::string gnuplot_text(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';  // the terminals are set to noenhanced
    out += c;
  }
  return out + "\"";
}

Figure draw_figure(const Tools& tools, const fs::path& stem, const std::string& body, int width,
                   int height) {
  tools.require_gnuplot();
  Figure figure{fs::path(stem).concat(".png"), fs::path(stem).concat(".svg")};
  const auto script_path = fs::path(stem).concat(".gp");
  std::string script = fmt::format("# Drawn by ncp; run `gnuplot {}` to redraw.\ncd {}\n",
                                   script_path.filename().string(),
                                   gnuplot_string(fs::absolute(stem).parent_path()));
  script += fmt::format(
      "set term pngcairo size {},{} font 'DejaVu Sans,10' noenhanced\nset output {}\n{}\nunset "
      "output\n",
      width, height, gnuplot_string(figure.png.filename()), body);
  script += fmt::format(
      "set term svg size {},{} font 'DejaVu Sans,10' noenhanced background rgb 'white'\n"
      "set output {}\n{}\nunset output\n",
      width, height, gnuplot_string(figure.svg.filename()), body);
  write_text_file_atomically(script_path, script);
  run_tool(tools.gnuplot, {script_path.string()}, fs::path(stem).concat(".log"));
  return figure;
}

std::string base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 |
                       static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    for (int shift = 18; shift >= 0; shift -= 6) out += kAlphabet[(v >> shift) & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (rest == 2) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace ncp::report
