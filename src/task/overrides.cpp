#include "task/overrides.hpp"

#include <fmt/format.h>

#include <optional>

#include "ncp/error.hpp"
#include "util/text.hpp"

namespace ncp::task_file {
namespace {

// Records `node` and everything in it as given by `option`.
void record_override(const toml::node& node, const std::string& option, OverrideSources& sources) {
  sources[&node] = option;
  if (const auto* t = node.as_table())
    for (const auto& [key, child] : *t) record_override(child, option, sources);
  if (const auto* a = node.as_array())
    for (const auto& child : *a) record_override(child, option, sources);
}

}  // namespace

void apply_override(toml::table& root, const std::string& assignment, OverrideSources& sources) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error(fmt::format("--set '{}': expected KEY=VALUE", assignment));
  const auto key_path = assignment.substr(0, eq);
  const auto value_text = assignment.substr(eq + 1);
  const std::string option = fmt::format("--set {}", key_path);
  // "v = 1\nhorizon = 5" would parse, and quietly drop the second line.
  if (value_text.find_first_of("\n\r") != std::string::npos)
    throw Error(fmt::format("{}: the value must be one line", option));
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value_text);
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert("v", value_text);  // a bare word: take it as a string
  }
  const toml::node& value = *parsed.get("v");
  toml::table* table = &root;
  const auto parts = detail::split(key_path, '.');
  for (std::size_t i = 0; i < parts.size(); ++i) {
    std::string_view part = parts[i];
    std::optional<std::size_t> index;
    if (const auto open = part.find('['); open != std::string_view::npos && part.back() == ']') {
      const auto n = detail::parse_integer(part.substr(open + 1, part.size() - open - 2));
      if (!n || *n < 0) throw Error(fmt::format("--set '{}': bad index in '{}'", assignment, part));
      index = static_cast<std::size_t>(*n);
      part = part.substr(0, open);
    }
    const bool last = i + 1 == parts.size();
    if (last && !index) {
      record_override(table->insert_or_assign(part, value).first->second, option, sources);
      return;
    }
    toml::node* node = table->get(part);
    if (index) {
      auto* array = node ? node->as_array() : nullptr;
      if (!array || *index >= array->size() || !(*array)[*index].is_table())
        throw Error(
            fmt::format("--set '{}': the task has no table '{}[{}]'", assignment, part, *index));
      table = (*array)[*index].as_table();
      if (last)
        throw Error(
            fmt::format("--set '{}': a key must follow '{}[{}]'", assignment, part, *index));
      continue;
    }
    if (!node) {  // a table the task does not have: made by this option
      node = table->insert_or_assign(part, toml::table{}).first->second.as_table();
      record_override(*node, option, sources);
    }
    if (!node->is_table())
      throw Error(fmt::format("--set '{}': '{}' is not a table", assignment, part));
    table = node->as_table();
  }
}

}  // namespace ncp::task_file
