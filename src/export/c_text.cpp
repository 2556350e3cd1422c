#include "export/c_text.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>

#include "ncp/error.hpp"
#include "ncp/export.hpp"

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

namespace {

constexpr std::array<std::string_view, 44> kCKeywords{
    "auto",     "break",  "case",     "char",     "const",    "continue", "default",  "do",
    "double",   "else",   "enum",     "extern",   "float",    "for",      "goto",     "if",
    "inline",   "int",    "long",     "register", "restrict", "return",   "short",    "signed",
    "sizeof",   "static", "struct",   "switch",   "typedef",  "union",    "unsigned", "void",
    "volatile", "while",  "bool",     "true",     "false",    "class",    "template", "namespace",
    "new",      "delete", "operator", "this"};

}  // namespace

bool is_c_keyword(std::string_view name) {
  return std::find(kCKeywords.begin(), kCKeywords.end(), name) != kCKeywords.end();
}

void open_header(CodeWriter& w, std::string_view macro) {
  w.line("#ifndef {}_H", macro);
  w.line("#define {}_H", macro);
  w.blank();
  w.line("#ifdef __cplusplus");
  w.line("extern \"C\" {{");
  w.line("#endif");
  w.blank();
}

void close_header(CodeWriter& w, std::string_view macro) {
  w.line("#ifdef __cplusplus");
  w.line("}}");
  w.line("#endif");
  w.blank();
  w.line("#endif /* {}_H */", macro);
}

}  // namespace ncp::detail

namespace ncp {

std::string to_string(const OperationCounts& c) {
  return fmt::format("{} exp, {} asin, {} tanh, {} multiplies, {} adds, {} divides, {} comparisons",
                     c.exp, c.asin, c.tanh, c.multiply, c.add, c.divide, c.compare);
}

using detail::is_c_keyword;

void check_export_name(std::string_view name) {
  const auto bad = [&](std::string_view why) {
    throw Error(fmt::format("--name '{}': {}", name, why));
  };
  if (name.empty()) bad("must not be empty");
  if (std::isdigit(static_cast<unsigned char>(name.front()))) bad("must not start with a digit");
  if (name.front() == '_') bad("must not start with '_' (reserved in C)");
  for (const char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_')
      bad("must be a C identifier: letters, digits and '_' only");
  if (is_c_keyword(name)) bad("is a C or C++ keyword");
}

std::string default_export_name(std::string_view task_name) {
  std::string name;
  for (const char c : task_name)
    name += std::isalnum(static_cast<unsigned char>(c))
                ? static_cast<char>(std::tolower(static_cast<unsigned char>(c)))
                : '_';
  const auto first = name.find_first_not_of('_');
  name = first == std::string::npos ? std::string() : name.substr(first);
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name.front()))) name = "ncp_" + name;
  if (is_c_keyword(name)) name += "_policy";
  return name;
}

}  // namespace ncp
