#pragma once
// Text helpers for generating C: literals, string and comment escaping, indented lines (and,
// in c_text.cpp, the export names of ncp/export.hpp: they are C identifiers).
#include <fmt/format.h>

#include <string>
#include <string_view>

namespace ncp::detail {

// A float literal that reads back as the float nearest to `value` ("0.0500000007f" style
// 9-digit form, always with a '.' or exponent). Throws ncp::Error naming `what` if the
// value is not finite or out of float range.
std::string float_literal(double value, std::string_view what);
// A C string literal (with quotes) for arbitrary text.
std::string c_string_literal(std::string_view text);
// Text safe inside a /* */ comment.
std::string comment_text(std::string_view text);
// A C (or C++) keyword, which no exported identifier may be.
bool is_c_keyword(std::string_view name);

// Accumulates generated code line by line with two-space indentation.
class CodeWriter {
 public:
  template <typename... Args>
  void line(fmt::format_string<Args...> format, Args&&... args) {
    text_.append(static_cast<std::size_t>(2 * depth_), ' ');
    fmt::format_to(std::back_inserter(text_), format, std::forward<Args>(args)...);
    text_ += '\n';
  }
  void blank() { text_ += '\n'; }
  void indent() { ++depth_; }
  void dedent() { --depth_; }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
  int depth_ = 0;
};

// The frame of a generated header around its declarations: the include guard MACRO_H and
// extern "C" for C++ callers (open after the opening comment, close at the end).
void open_header(CodeWriter& w, std::string_view macro);
void close_header(CodeWriter& w, std::string_view macro);

}  // namespace ncp::detail
