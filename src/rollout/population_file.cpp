// Population files for `ncp evaluate --population`: numpy's .npy (the 2-D float64 arrays
// an optimiser written with numpy saves) and CSV.
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include <fmt/format.h>

#include "ncp/error.hpp"
#include "ncp/files.hpp"
#include "ncp/population.hpp"
#include "util/text.hpp"

namespace ncp {
namespace {

constexpr std::string_view kNpyMagic = "\x93NUMPY";

std::uint32_t little_endian(std::string_view bytes) {
  std::uint32_t value = 0;
  for (std::size_t i = bytes.size(); i-- > 0;)
    value = value << 8 | static_cast<unsigned char>(bytes[i]);
  return value;
}

// The text after `'key':` in a .npy header (a Python dict literal), or nothing.
std::optional<std::string_view> header_value(std::string_view header, std::string_view key) {
  const auto at = header.find(fmt::format("'{}':", key));
  if (at == std::string_view::npos) return std::nullopt;
  return detail::trim(header.substr(at + key.size() + 3));
}

// numpy.save's header: {'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }
void read_npy_header(std::string_view header, std::string_view source, ParameterTable& table) {
  const auto fail = [&](const std::string& what) {
    throw Error(
        fmt::format("{}: {} (ncp reads 2-D little-endian float64 arrays in C order, as "
                    "numpy.save(path, np.ascontiguousarray(a, dtype='<f8')) writes)",
                    source, what));
  };
  const auto descr = header_value(header, "descr");
  const auto fortran = header_value(header, "fortran_order");
  const auto shape = header_value(header, "shape");
  if (!descr || !fortran || !shape) fail("not a .npy header with descr, fortran_order and shape");
  const auto quoted = descr->substr(0, descr->find(',', 1));
  if (quoted != "'<f8'") fail(fmt::format("the array's dtype is {}, not '<f8'", quoted));
  if (!fortran->starts_with("False")) fail("the array is in Fortran order");
  const auto close = shape->find(')');
  if (!shape->starts_with("(") || close == std::string_view::npos) fail("unreadable shape");
  std::vector<long long> sides;
  for (const auto part : detail::split(shape->substr(1, close - 1), ',')) {
    const auto text = detail::trim(part);
    if (text.empty()) continue;
    const auto side = detail::parse_integer(text);
    if (!side || *side < 0) fail(fmt::format("unreadable shape ({})", shape->substr(0, close + 1)));
    sides.push_back(*side);
  }
  if (sides.size() != 2)
    fail(
        fmt::format("the array is {}-D, not 2-D (one parameter vector per row; a single "
                    "vector v is v.reshape(1, -1))",
                    sides.size()));
  table.rows = static_cast<std::size_t>(sides[0]);
  table.columns = static_cast<std::size_t>(sides[1]);
}

}  // namespace

ParameterTable parse_npy(std::string_view bytes, std::string_view source) {
  static_assert(std::endian::native == std::endian::little, "the .npy reader copies '<f8' as is");
  if (!bytes.starts_with(kNpyMagic) || bytes.size() < 10)
    throw Error(fmt::format("{}: not a .npy file (no \\x93NUMPY magic)", source));
  const int major = static_cast<unsigned char>(bytes[6]);
  if (major < 1 || major > 3)
    throw Error(fmt::format("{}: .npy format version {} (ncp reads 1 to 3)", source, major));
  const std::size_t length_size = major == 1 ? 2 : 4;
  if (bytes.size() < 8 + length_size) throw Error(fmt::format("{}: truncated .npy header", source));
  const std::size_t header_length = little_endian(bytes.substr(8, length_size));
  const std::size_t data_start = 8 + length_size + header_length;
  if (bytes.size() < data_start) throw Error(fmt::format("{}: truncated .npy header", source));
  ParameterTable table;
  read_npy_header(bytes.substr(8 + length_size, header_length), source, table);
  const std::size_t limit = std::numeric_limits<std::size_t>::max() / sizeof(double);
  if (table.columns != 0 && table.rows > limit / table.columns)
    throw Error(fmt::format("{}: the array's shape is too large", source));
  const std::size_t count = table.rows * table.columns;
  if (bytes.size() - data_start != count * sizeof(double))
    throw Error(fmt::format("{}: {} bytes of data for a {} x {} float64 array ({} expected)",
                            source, bytes.size() - data_start, table.rows, table.columns,
                            count * sizeof(double)));
  table.values.resize(count);
  if (count > 0)
    std::memcpy(table.values.data(), bytes.data() + data_start, count * sizeof(double));
  return table;
}

ParameterTable parse_population_csv(std::string_view text, std::string_view source) {
  ParameterTable table;
  for (const auto& row : detail::parse_number_rows(text, source)) {
    if (table.rows > 0 && row.values.size() != table.columns)
      throw Error(fmt::format("{}:{}: {} values, the rows above have {}", source, row.line,
                              row.values.size(), table.columns));
    table.columns = row.values.size();
    table.values.insert(table.values.end(), row.values.begin(), row.values.end());
    ++table.rows;
  }
  return table;
}

ParameterTable read_population_file(const std::filesystem::path& path) {
  const std::string bytes = read_text_file(path);
  const bool npy = path.extension() == ".npy" || std::string_view(bytes).starts_with(kNpyMagic);
  auto table = npy ? parse_npy(bytes, path.string()) : parse_population_csv(bytes, path.string());
  if (table.rows == 0)
    throw Error(fmt::format("{}: no parameter vectors (no rows)", path.string()));
  return table;
}

}  // namespace ncp
