#pragma once
// Data files (circuits/, tasks/) compiled into the library.
#include <cstddef>
#include <span>

namespace ncp::detail {
struct EmbeddedFile {
  const char* path;  // "circuits/tw.ncp", "tasks/mountaincar-gym.toml", ...
  const char* data;
  std::size_t size;
};
std::span<const EmbeddedFile> embedded_files();
}  // namespace ncp::detail
