#include "util/text.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "ncp/error.hpp"

namespace ncp::detail {

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines = split(text, '\n');
  if (!lines.empty() && lines.back().empty()) lines.pop_back();
  return lines;
}

std::vector<std::string_view> split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const auto end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string_view::npos ? end : end - start));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return parts;
}

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

std::optional<double> parse_double(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::optional<long long> parse_integer(std::string_view text) {
  long long value = 0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

namespace {

// What a field reads as: a word (such as a column name) or a number, finite or not ("nan",
// "-inf" and "1e999", beyond a double's range, all read as numbers, to be refused as such).
struct NumberField {
  bool number = false;
  bool in_range = true;
  double value = 0;
};

NumberField read_number_field(std::string_view field) {
  field = trim(field);
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  NumberField f;
  const auto* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, f.value);
  f.number =
      !field.empty() && ptr == end && (ec == std::errc() || ec == std::errc::result_out_of_range);
  f.in_range = ec == std::errc();
  return f;
}

}  // namespace

std::vector<NumberRow> parse_number_rows(std::string_view text, std::string_view source) {
  std::vector<NumberRow> rows;
  bool first_row = true;
  int line_number = 0;
  for (const auto line : split_lines(text)) {
    ++line_number;
    if (trim(line).empty()) continue;
    const auto fields = split(line, ',');
    NumberRow row{line_number, {}};
    bool any_word = false;
    for (std::size_t c = 0; c < fields.size(); ++c) {
      const auto field = read_number_field(fields[c]);
      if (!field.number) {
        any_word = true;
        continue;
      }
      if (!field.in_range || !std::isfinite(field.value))
        throw Error(
            fmt::format("{}:{}: column {} ('{}') is {}", source, line_number, c, trim(fields[c]),
                        field.in_range ? "not a finite number" : "out of a double's range"));
      row.values.push_back(field.value);
    }
    const bool header = first_row && row.values.empty();  // a first row of names only
    first_row = false;
    if (header) continue;
    if (any_word)
      throw Error(
          fmt::format("{}:{}: not a row of numbers: '{}'", source, line_number, trim(line)));
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace ncp::detail
