// The observation table of `ncp simulate --observations` (apps/csv.cpp): the first byte picks
// the number of columns (1 to 8), the rest is the file. Any input is either rows of exactly
// that many finite numbers that read back bit for bit when written out, or one clear line
// naming the input.
#include <fmt/format.h>

#include "csv.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ncp;
  if (size == 0) return 0;
  const int columns = 1 + data[0] % 8;
  std::vector<std::vector<double>> rows;
  try {
    rows = cli::parse_numeric_csv(fuzz::as_text(data + 1, size - 1), "fuzz.csv", columns);
  } catch (const Error& e) {
    fuzz::check_rejection(e, {"fuzz.csv:"});
    return 0;
  }
  fuzz::note("accepted");
  fuzz::check(!rows.empty(), "an accepted table has no rows");
  std::string text;
  for (const auto& row : rows) {
    fuzz::check(static_cast<int>(row.size()) == columns, "a row of the wrong width");
    for (std::size_t i = 0; i < row.size(); ++i) {
      fuzz::check(std::isfinite(row[i]), "a non-finite observation");
      text += fmt::format("{}{}", i ? "," : "", row[i]);
    }
    text += '\n';
  }
  std::vector<std::vector<double>> back;
  try {
    back = cli::parse_numeric_csv(text, "round-trip.csv", columns);
  } catch (const Error& e) {
    fuzz::fail("a written table cannot be read back", e.what());
  }
  fuzz::check(back.size() == rows.size(), "the round trip changed the number of rows");
  for (std::size_t r = 0; r < rows.size(); ++r)
    fuzz::check(fuzz::same_bits(rows[r], back[r]), "the round trip changed a value", text);
  return 0;
}
