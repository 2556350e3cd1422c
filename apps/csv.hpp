#pragma once
// CSV in and out for the CLI: numeric tables with a header.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace ncp::cli {

// Rows of finite numbers. A first row of names only (no field reads as a number) is a header
// and skipped; a row mixing numbers and words, a nan or inf anywhere (the first row too) and a
// row without `columns` values are errors naming FILE:LINE.
std::vector<std::vector<double>> read_numeric_csv(const std::filesystem::path& path, int columns);
// The same for text read from `source` (the name messages give).
std::vector<std::vector<double>> parse_numeric_csv(std::string_view text, std::string_view source,
                                                   int columns);

class CsvWriter {
 public:
  explicit CsvWriter(const std::filesystem::path& path);  // "-" writes to stdout
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  void header(const std::vector<std::string>& names);
  void row(const std::vector<double>& values);
  void close();  // flushes and reports a failed write

 private:
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::string line_;
};

}  // namespace ncp::cli
