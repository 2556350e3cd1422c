// Measures the stack use of an exported controller's step with the compiler's -fstack-usage
// (GCC and Clang write one "file:line:col:function<TAB>bytes<TAB>qualifier" line per
// function they emitted).
#include <fmt/format.h>
#include <stdlib.h>  // mkdtemp (POSIX)

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/export.hpp"

namespace ncp {
namespace {

struct Frame {
  long bytes;
  bool bounded;
};
using Frames = std::map<std::string, Frame>;

std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

Frames parse_stack_usage(const std::string& text) {
  Frames frames;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    const auto tab = line.find('\t');
    if (tab == std::string::npos) continue;
    const auto colon = line.rfind(':', tab);
    const std::string function = line.substr(colon == std::string::npos ? 0 : colon + 1,
                                             tab - (colon == std::string::npos ? 0 : colon + 1));
    std::istringstream rest(line.substr(tab + 1));
    long bytes = 0;
    std::string qualifier;
    if (!(rest >> bytes)) continue;
    rest >> qualifier;
    frames[function] = {bytes, qualifier.find("dynamic") == std::string::npos ||
                                   qualifier.find("bounded") != std::string::npos};
  }
  return frames;
}

// The generated code's call graph (export_c.cpp). A function the compiler inlined has no
// frame of its own; its callees then count as callees of the function it was inlined into.
class StackSum {
 public:
  StackSum(const std::string& name, const Frames& frames) : frames_(frames) {
    const auto f = [&name](const char* suffix) { return name + suffix; };
    calls_ = {{f("_step"), {f("_warmup"), f("_advance"), f("_decode")}},
              {f("_warmup"), {f("_advance")}},
              {f("_advance"), {f("_encode"), f("_unfold")}},
              {f("_encode"), {f("_min")}},
              {f("_decode"), {f("_activation")}}};
  }
  // Deepest stack below and including `function` (which must have a frame).
  Frame total(const std::string& function) const {
    const Frame own = frames_.at(function);
    const Frame below = deepest_callee(function);
    return {own.bytes + below.bytes, own.bounded && below.bounded};
  }

 private:
  Frame deepest_callee(const std::string& function) const {
    Frame deepest{0, true};
    const auto it = calls_.find(function);
    if (it == calls_.end()) return deepest;
    for (const auto& callee : it->second) {
      const Frame f = frames_.count(callee) ? total(callee) : deepest_callee(callee);
      if (f.bytes > deepest.bytes) deepest.bytes = f.bytes;
      deepest.bounded = deepest.bounded && f.bounded;
    }
    return deepest;
  }

  const Frames& frames_;
  std::map<std::string, std::vector<std::string>> calls_;
};

// A temporary directory removed with the object.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "ncp-export-XXXXXX").string();
    if (::mkdtemp(pattern.data())) path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::optional<StackUsage> measure_step_stack(const ExportedController& code,
                                             const std::string& compiler,
                                             std::string& diagnostics) {
  ScratchDir dir;
  if (dir.path().empty()) {
    diagnostics = "cannot create a temporary directory";
    return std::nullopt;
  }
  write_exported(code, dir.path());
  const std::string command =
      fmt::format("cd {} && {} -fstack-usage -c {}.c -o {}.o >compiler.log 2>&1",
                  shell_quote(dir.path().string()), compiler, code.name, code.name);
  const int status = std::system(command.c_str());
  if (status != 0) {
    diagnostics = fmt::format("`{} -fstack-usage -c {}.c` failed: {}", compiler, code.name,
                              slurp(dir.path() / "compiler.log"));
    return std::nullopt;
  }
  const Frames frames = parse_stack_usage(slurp(dir.path() / (code.name + ".su")));
  if (!frames.count(code.name + "_step")) {
    diagnostics = fmt::format("`{}` wrote no stack usage for {}_step", compiler, code.name);
    return std::nullopt;
  }
  const Frame step = StackSum(code.name, frames).total(code.name + "_step");
  return StackUsage{step.bytes, step.bounded, compiler};
}

std::pair<std::filesystem::path, std::filesystem::path> write_exported(
    const ExportedController& code, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(fmt::format("{}: cannot create directory: {}", dir.string(), ec.message()));
  const auto header = dir / (code.name + ".h");
  const auto source = dir / (code.name + ".c");
  write_text_file_atomically(header, code.header);
  write_text_file_atomically(source, code.source);
  return {header, source};
}

}  // namespace ncp
