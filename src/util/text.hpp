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

}  // namespace ncp::detail
