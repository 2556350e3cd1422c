#include "csv.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string_view>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "util/text.hpp"

namespace ncp::cli {

namespace {

// What a field holds: a word (such as a column name), or something that reads as a number,
// finite or not ("nan", "-inf" and "INF" do; so does "1e999", out of a double's range).
struct Token {
  bool number = false;
  bool in_range = true;
  double value = 0;
};

Token read_token(std::string_view field) {
  field = detail::trim(field);
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  Token t;
  const auto* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, t.value);
  t.number =
      !field.empty() && ptr == end && (ec == std::errc() || ec == std::errc::result_out_of_range);
  t.in_range = ec == std::errc();
  return t;
}

}  // namespace

std::vector<std::vector<double>> read_numeric_csv(const std::filesystem::path& path, int columns) {
  return parse_numeric_csv(read_text_file(path), path.string(), columns);
}

std::vector<std::vector<double>> parse_numeric_csv(std::string_view text, std::string_view source,
                                                   int columns) {
  std::vector<std::vector<double>> rows;
  bool first_row = true;
  int line_number = 0;
  for (const auto line : detail::split_lines(text)) {
    ++line_number;
    if (detail::trim(line).empty()) continue;
    const auto fields = detail::split(line, ',');
    std::vector<double> row;
    bool any_word = false;
    for (const auto field : fields) {
      const auto token = read_token(field);
      if (!token.number) {
        any_word = true;
        continue;
      }
      if (!token.in_range || !std::isfinite(token.value))
        throw Error(
            fmt::format("{}:{}: '{}' is {}", source, line_number, detail::trim(field),
                        token.in_range ? "not a finite number" : "out of a double's range"));
      row.push_back(token.value);
    }
    const bool header = first_row && row.empty();  // a first row of names only
    first_row = false;
    if (header) continue;
    if (any_word)
      throw Error(fmt::format("{}:{}: not a row of numbers: '{}'", source, line_number,
                              detail::trim(line)));
    if (static_cast<int>(row.size()) != columns)
      throw Error(fmt::format("{}:{}: expected {} values (the observation size), got {}", source,
                              line_number, columns, row.size()));
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw Error(fmt::format("{}: no observation rows", source));
  return rows;
}

CsvWriter::CsvWriter(const std::filesystem::path& path) : path_(path) {
  file_ = path == "-" ? stdout : std::fopen(path.c_str(), "w");
  if (!file_) throw Error(fmt::format("{}: cannot write file", path.string()));
}

CsvWriter::~CsvWriter() {
  if (file_ && file_ != stdout) std::fclose(file_);
}

void CsvWriter::header(const std::vector<std::string>& names) {
  line_.clear();
  for (std::size_t i = 0; i < names.size(); ++i) line_ += (i ? "," : "") + names[i];
  line_ += '\n';
  std::fputs(line_.c_str(), file_);
}

void CsvWriter::row(const std::vector<double>& values) {
  line_.clear();
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line_ += ',';
    fmt::format_to(std::back_inserter(line_), "{}", values[i]);
  }
  line_ += '\n';
  std::fputs(line_.c_str(), file_);
}

void CsvWriter::close() {
  const bool failed = std::fflush(file_) != 0 || std::ferror(file_);
  if (file_ != stdout) std::fclose(file_);
  file_ = nullptr;
  if (failed) throw Error(fmt::format("{}: write failed", path_.string()));
}

}  // namespace ncp::cli
