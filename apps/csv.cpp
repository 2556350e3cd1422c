#include "csv.hpp"

#include <fmt/format.h>

#include <cstdio>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "util/text.hpp"

namespace ncp::cli {

std::vector<std::vector<double>> read_numeric_csv(const std::filesystem::path& path, int columns) {
  const auto text = read_text_file(path);
  std::vector<std::vector<double>> rows;
  int line_number = 0;
  for (const auto line : detail::split_lines(text)) {
    ++line_number;
    if (detail::trim(line).empty()) continue;
    const auto fields = detail::split(line, ',');
    std::vector<double> row;
    bool numeric = true;
    for (const auto field : fields) {
      const auto v = detail::parse_double(detail::trim(field));
      if (!v) {
        numeric = false;
        break;
      }
      row.push_back(*v);
    }
    if (!numeric) {
      if (rows.empty() && line_number == 1) continue;  // header
      throw Error(fmt::format("{}:{}: not a row of numbers: '{}'", path.string(), line_number,
                              detail::trim(line)));
    }
    if (static_cast<int>(row.size()) != columns)
      throw Error(fmt::format("{}:{}: expected {} values (the observation size), got {}",
                              path.string(), line_number, columns, row.size()));
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw Error(fmt::format("{}: no observation rows", path.string()));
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
