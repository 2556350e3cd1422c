#pragma once
// What the circuit files' readers and writers share (circuit_io.cpp: ncp's own format;
// bnn_io.cpp: the original's .bnn and .projection): error positions, projection matrices as
// text. Not public API.
#include <fmt/format.h>

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "util/text.hpp"

namespace ncp::detail {

// Reports errors as "SOURCE:LINE: message".
struct LineContext {
  std::string_view source;
  int line = 0;
  [[noreturn]] void fail(const std::string& message) const {
    throw Error(fmt::format("{}:{}: {}", source, line, message));
  }
};

// A matrix given as a header statement `KEYWORD ... ROWS COLS` and then ROWS lines of COLS
// numbers each: the `projection` statements of .ncp files and the `w_in`/`w_out` blocks of the
// original's .projection files.
class MatrixReader {
 public:
  bool reading() const { return remaining_ > 0; }

  void start(Matrix& target, std::string_view rows, std::string_view cols, std::string_view what,
             const LineContext& context) {
    const auto r = parse_integer(rows);
    const auto c = parse_integer(cols);
    if (!r || !c || *r < 1 || *c < 1 || *r > kMaxProjectionSide || *c > kMaxProjectionSide ||
        *r * *c > kMaxProjectionEntries)
      context.fail(
          fmt::format("{}: need ROWS COLS, each from 1 to {} with at most {} entries, "
                      "got '{} {}'",
                      what, kMaxProjectionSide, kMaxProjectionEntries, rows, cols));
    if (!target.empty()) context.fail(fmt::format("{} given twice", what));
    target = Matrix{static_cast<int>(*r), static_cast<int>(*c), {}};
    target.values.reserve(static_cast<std::size_t>(*r * *c));
    target_ = &target;
    what_ = what;
    remaining_ = target.rows;
  }

  void row(const std::vector<std::string_view>& words, const LineContext& context) {
    if (!parse_double(words[0]))  // a statement where a row should be
      context.fail(fmt::format("{}: {} of its {} rows are missing before '{}'", what_, remaining_,
                               target_->rows, words[0]));
    if (static_cast<int>(words.size()) != target_->cols)
      context.fail(fmt::format("{}: row {} has {} numbers, expected {}", what_,
                               target_->rows - remaining_ + 1, words.size(), target_->cols));
    const Bounds bounds = ParameterBounds{}.projection;
    for (const auto word : words) {
      const auto v = parse_double(word);
      if (!v) context.fail(fmt::format("{}: '{}' is not a number", what_, word));
      if (!bounds.contains(*v))
        context.fail(
            fmt::format("{}: entry {} is outside [{}, {}]", what_, *v, bounds.lower, bounds.upper));
      target_->values.push_back(*v);
    }
    --remaining_;
  }

  // At a statement or the end of the file: the rows must all have come.
  void require_complete(const LineContext& context) const {
    if (reading())
      context.fail(
          fmt::format("{}: {} of its {} rows are missing", what_, remaining_, target_->rows));
  }

 private:
  Matrix* target_ = nullptr;
  std::string what_;
  int remaining_ = 0;
};

inline void add_projection(Circuit& circuit, Projection projection, const LineContext& context) {
  try {
    circuit.set_projection(std::move(projection));
  } catch (const Error& e) {
    context.fail(e.what());
  }
}

inline std::string format_matrix_rows(const Matrix& m) {
  std::string out;
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) out += fmt::format("{}{}", c ? " " : "  ", m.at(r, c));
    out += '\n';
  }
  return out;
}

}  // namespace ncp::detail
