#pragma once
// Small line-oriented parsing helpers shared by the file readers (not public API).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ncp::detail {

std::vector<std::string_view> split_words(std::string_view line);
std::vector<std::string_view> split_lines(std::string_view text);
std::vector<std::string_view> split(std::string_view text, char separator);
std::string_view trim(std::string_view text);
// A finite number written in full (no trailing characters), or nothing.
std::optional<double> parse_double(std::string_view text);
std::optional<long long> parse_integer(std::string_view text);

// One row of a numeric CSV table and the line it came from (1-based).
struct NumberRow {
  int line = 0;
  std::vector<double> values;
};
// The rows of finite numbers of a CSV text. A first row of names only (no field reads as a
// number) is a header and skipped; a row mixing numbers and words, and a nan, inf or number
// beyond a double's range anywhere, are errors (ncp::Error) naming SOURCE:LINE. Row widths are
// the caller's to check.
std::vector<NumberRow> parse_number_rows(std::string_view text, std::string_view source);

}  // namespace ncp::detail
