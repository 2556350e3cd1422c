// Network files (docs/network-format.md): JSON with every double in the shortest form that reads
// back to the same bits, read with one message naming the file and the field for anything else.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "ncp/error.hpp"
#include "ncp/files.hpp"
#include "ncp/network.hpp"

namespace ncp {
namespace {

using nlohmann::json;

constexpr std::string_view kFormat = "ncp-network";
constexpr int kVersion = 1;
constexpr std::uint64_t kMaxSize = 4096;
constexpr std::array<std::string_view, 8> kKeys{"format", "version", "kind",       "hidden",
                                                "inputs", "outputs", "parameters", "comment"};

// Invalid UTF-8 in a comment becomes U+FFFD rather than failing the save of a trained network.
std::string dump(const json& value) {
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

// A value as a message may quote it: never a dump of an array or object, whose nesting a
// hostile file controls (dumping recurses).
std::string shown(const json& value) {
  constexpr std::size_t kLongest = 60;
  if (value.is_string()) {
    const auto& s = value.get_ref<const std::string&>();
    return s.size() <= kLongest ? dump(value) : dump(s.substr(0, kLongest)) + "...";
  }
  if (value.is_number() || value.is_boolean() || value.is_null()) return dump(value);
  return std::string("an ") + value.type_name();
}

// nlohmann's what() without its "[json.exception.parse_error.101] " prefix.
std::string_view description(const json::exception& e) {
  std::string_view what = e.what();
  const auto end = what.find("] ");
  return what.starts_with("[json.exception.") && end != std::string_view::npos
             ? what.substr(end + 2)
             : what;
}

const json& field(const json& root, std::string_view key, std::string_view hint) {
  const auto it = root.find(key);
  if (it == root.end()) throw Error(fmt::format("missing \"{}\" ({})", key, hint));
  return *it;
}

// A JSON integer in [1, 4096], or 0.
int size_value(const json& value) {
  if (!value.is_number_unsigned()) return 0;
  const auto u = value.get<std::uint64_t>();
  return u >= 1 && u <= kMaxSize ? static_cast<int>(u) : 0;
}

int size_field(const json& root, std::string_view key) {
  const json& value = field(root, key, "an integer in [1, 4096]");
  const int size = size_value(value);
  if (size == 0)
    throw Error(fmt::format("\"{}\" is {}: it must be an integer in [1, 4096]", key, shown(value)));
  return size;
}

void check_header(const json& root) {
  const json& format = field(root, "format", "a network file has \"format\": \"ncp-network\"");
  if (!format.is_string() || format.get_ref<const std::string&>() != kFormat)
    throw Error(fmt::format("\"format\" is {}, not \"{}\"", shown(format), kFormat));
  const json& version = field(root, "version", "this ncp reads version 1");
  if (!version.is_number_unsigned() || version.get<std::uint64_t>() != kVersion)
    throw Error(fmt::format("unsupported \"version\" {} (this ncp reads version {})",
                            shown(version), kVersion));
  for (const auto& item : root.items())
    if (std::find(kKeys.begin(), kKeys.end(), item.key()) == kKeys.end())
      throw Error(fmt::format("unknown key {} (a network file has {})", dump(item.key()),
                              fmt::join(kKeys, ", ")));
  if (const auto it = root.find("comment"); it != root.end() && !it->is_string())
    throw Error(fmt::format("\"comment\" is {}: it must be a string", shown(*it)));
}

NetworkSpec read_spec(const json& root) {
  NetworkSpec spec;
  const json& kind = field(root, "kind", "\"mlp\" or \"lstm\"");
  if (kind == "lstm")
    spec.kind = NetworkKind::lstm;
  else if (kind != "mlp")
    throw Error(fmt::format("\"kind\" is {}: it must be \"mlp\" or \"lstm\"", shown(kind)));
  const json& hidden = field(root, "hidden", "the hidden sizes, [] for a linear mlp");
  if (!hidden.is_array())
    throw Error(
        fmt::format("\"hidden\" is {}: it must be a list of integers in [1, 4096]", shown(hidden)));
  for (std::size_t k = 0; k < hidden.size(); ++k) {
    const int size = size_value(hidden[k]);
    if (size == 0)
      throw Error(fmt::format("\"hidden\"[{}] is {}: it must be an integer in [1, 4096]", k,
                              shown(hidden[k])));
    spec.hidden.push_back(size);
  }
  if (spec.kind == NetworkKind::lstm && spec.hidden.size() != 1)
    throw Error(fmt::format("\"hidden\" has {} sizes: an lstm has exactly one", hidden.size()));
  return spec;
}

// The count Network's constructor allocates, worked out first so that a small file cannot make
// it allocate a huge network: the file's "parameters" must hold exactly this many.
std::size_t implied_count(const NetworkSpec& spec, std::size_t inputs, std::size_t outputs) {
  if (spec.kind == NetworkKind::lstm) {
    const auto h = static_cast<std::size_t>(spec.hidden[0]);
    return 4 * h * (inputs + h) + 4 * h + outputs * h + outputs;
  }
  std::size_t count = 0, fan_in = inputs;
  for (const int units : spec.hidden) {
    count += static_cast<std::size_t>(units) * (fan_in + 1);
    fan_in = static_cast<std::size_t>(units);
  }
  return count + outputs * (fan_in + 1);
}

std::vector<double> read_parameters(const json& root, const NetworkSpec& spec, int inputs,
                                    int outputs) {
  const json& values = field(root, "parameters", "the list of weights");
  if (!values.is_array())
    throw Error(fmt::format("\"parameters\" is {}: it must be a list of numbers", shown(values)));
  const auto expected =
      implied_count(spec, static_cast<std::size_t>(inputs), static_cast<std::size_t>(outputs));
  if (values.size() != expected)
    throw Error(fmt::format(
        "\"parameters\" has {} values, but {} with {} inputs and {} outputs has {} parameters",
        values.size(), to_string(spec), inputs, outputs, expected));
  std::vector<double> parameters;
  parameters.reserve(expected);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!values[i].is_number())
      throw Error(fmt::format("parameters[{}] is {}: it must be a number", i, shown(values[i])));
    parameters.push_back(values[i].get<double>());
  }
  return parameters;
}

Network network_from_json(const json& root) {
  if (!root.is_object())
    throw Error(fmt::format("the file is {}, not a JSON object with \"format\": \"{}\"",
                            shown(root), kFormat));
  check_header(root);
  const NetworkSpec spec = read_spec(root);
  const int inputs = size_field(root, "inputs");
  const int outputs = size_field(root, "outputs");
  const auto parameters = read_parameters(root, spec, inputs, outputs);
  Network network(spec, inputs, outputs);
  network.set_parameters(parameters);  // its message names parameters[i] and the weight
  return network;
}

}  // namespace

std::string network_text(const Network& network, std::string_view comment) {
  std::string hidden, parameters;
  for (const int h : network.spec().hidden)
    hidden += fmt::format("{}{}", hidden.empty() ? "" : ", ", h);
  for (const double v : network.parameters())
    parameters += (parameters.empty() ? "" : ", ") + dump(v);
  std::string text = fmt::format(
      "{{\n  \"format\": \"{}\",\n  \"version\": {},\n  \"kind\": {},\n  \"hidden\": [{}],\n"
      "  \"inputs\": {},\n  \"outputs\": {},\n  \"parameters\": [{}]",
      kFormat, kVersion, dump(network.spec().kind == NetworkKind::lstm ? "lstm" : "mlp"), hidden,
      network.inputs(), network.outputs(), parameters);
  if (!comment.empty()) text += ",\n  \"comment\": " + dump(std::string(comment));
  return text + "\n}\n";
}

Network parse_network(std::string_view text, std::string_view source) {
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    throw Error(fmt::format("{}: not valid JSON (at byte {}): {}", source, e.byte, description(e)));
  } catch (const json::exception& e) {  // a number too large for a double
    throw Error(fmt::format("{}: not valid JSON: {}", source, description(e)));
  }
  try {
    return network_from_json(root);
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", source, e.what()));
  } catch (const json::exception& e) {
    throw Error(fmt::format("{}: {}", source, description(e)));
  }
}

void save_network(const Network& network, const std::filesystem::path& path,
                  std::string_view comment) {
  write_text_file_atomically(path, network_text(network, comment));
}

Network load_network(const std::filesystem::path& path) {
  return parse_network(read_text_file(path), path.string());
}

bool is_network_text(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\n\r\f\v");
  return first != std::string_view::npos && text[first] == '{';
}

}  // namespace ncp
