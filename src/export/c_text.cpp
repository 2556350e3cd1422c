#include "export/c_text.hpp"

#include <cmath>
#include <limits>

#include "ncp/error.hpp"

namespace ncp::detail {

std::string float_literal(double value, std::string_view what) {
  if (!std::isfinite(value) || std::abs(value) > std::numeric_limits<float>::max())
    throw Error(fmt::format("cannot export {} = {}: not a finite float32 value", what, value));
  // The float's exact value printed to 9 significant digits always reads back as that float.
  std::string text = fmt::format("{:.9g}", static_cast<double>(static_cast<float>(value)));
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text + "f";
}

std::string c_string_literal(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (byte < 0x20 || byte >= 0x7f) {
      out += fmt::format("\\{:03o}", byte);  // octal escapes stop after three digits
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string comment_text(std::string_view text) {
  std::string out;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    // Never close the comment early nor open a nested one.
    if ((c == '/' && !out.empty() && out.back() == '*') ||
        (c == '*' && !out.empty() && out.back() == '/'))
      out += ' ';
    out += (byte < 0x20 || byte >= 0x7f) ? '?' : c;
  }
  return out;
}

}  // namespace ncp::detail
