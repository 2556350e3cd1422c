#include "csv.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <string_view>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "util/text.hpp"

namespace ncp::cli {

std::vector<std::vector<double>> read_numeric_csv(const std::filesystem::path& path, int columns) {
  return parse_numeric_csv(read_text_file(path), path.string(), columns);
}

std::vector<std::vector<double>> parse_numeric_csv(std::string_view text, std::string_view source,
                                                   int columns) {
  std::vector<std::vector<double>> rows;
  for (auto& row : detail::parse_number_rows(text, source)) {
    if (static_cast<int>(row.values.size()) != columns)
      throw Error(fmt::format("{}:{}: expected {} values (the observation size), got {}", source,
                              row.line, columns, row.values.size()));
    rows.push_back(std::move(row.values));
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
