#pragma once
// `--set KEY=VALUE` on a parsed task document (docs/task-format.md "Overrides").
#include <toml++/toml.h>
#include <string>

#include "task/table_reader.hpp"

namespace ncp::task_file {

// "a.b[2].c=value": sets that key, parsing the value as TOML (or as a string if it is not),
// and records in `sources` which nodes the option put there.
void apply_override(toml::table& root, const std::string& assignment, OverrideSources& sources);

}  // namespace ncp::task_file
