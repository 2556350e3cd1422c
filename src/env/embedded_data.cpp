#include "env/embedded_data.hpp"

#include <fmt/format.h>

#include "ncp/error.hpp"
#include "util/embedded.hpp"

namespace ncp::env {

std::string_view embedded_text(std::string_view path) {
  for (const auto& file : detail::embedded_files())
    if (path == file.path) return {file.data, file.size};
  throw Error(
      fmt::format("{}: no such compiled-in data file (the build embeds models/, tasks/, "
                  "circuits/ and src/report/viewer/)",
                  path));
}

}  // namespace ncp::env
