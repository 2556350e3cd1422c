// Baseline networks (network.hpp, docs/network-format.md): the spec text, the layout of the flat
// parameter vector, and one step of an mlp or an lstm.
#include "ncp/network.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "ncp/error.hpp"

namespace ncp {
namespace {

constexpr int kMaxSize = 4096;  // of a layer, and of a network's inputs and outputs
constexpr std::string_view kAcceptedSpecs =
    "accepted: mlp, mlp:N or mlp:N,N,... and lstm:N, each N an integer in [1, 4096]";

[[noreturn]] void bad_spec(std::string_view text, std::string_view why) {
  throw Error(fmt::format("network spec '{}': {} ({})", text, why, kAcceptedSpecs));
}

// One item of a spec's size list, or 0 when it is not an integer in [1, 4096]. Digits only: a
// sign or a space would make the same network print differently from how it was asked for.
int parse_size(std::string_view item) {
  if (item.empty() || item.size() > 4) return 0;
  int value = 0;
  for (const char c : item) {
    if (c < '0' || c > '9') return 0;
    value = value * 10 + (c - '0');
  }
  return value <= kMaxSize ? value : 0;
}

void check_spec(const NetworkSpec& spec) {
  for (const int h : spec.hidden)
    if (h < 1 || h > kMaxSize)
      throw Error(fmt::format("network {}: hidden size {} is outside [1, {}]", to_string(spec), h,
                              kMaxSize));
  if (spec.kind == NetworkKind::lstm && spec.hidden.size() != 1)
    throw Error(fmt::format("network {}: an lstm has exactly one hidden size, not {}",
                            to_string(spec), spec.hidden.size()));
}

void check_size(std::string_view what, int value) {
  if (value < 1 || value > kMaxSize)
    throw Error(fmt::format("network {} = {} is outside [1, {}]", what, value, kMaxSize));
}

// One layer's share of the flat vector: its units x fan_in matrix (row-major), then its biases.
struct Block {
  std::size_t units, fan_in;
  std::size_t size() const { return units * (fan_in + 1); }
};

// Calls f(layer, block) for every block in parameter order; layer is the hidden layer's index
// (0-based) or -1 for the output layer.
template <class F>
void for_each_block(const NetworkSpec& spec, int inputs, int outputs, F f) {
  const auto in = static_cast<std::size_t>(inputs);
  const auto out = static_cast<std::size_t>(outputs);
  if (spec.kind == NetworkKind::lstm) {
    const auto h = static_cast<std::size_t>(spec.hidden.at(0));
    f(0, Block{4 * h, in + h});
    f(-1, Block{out, h});
    return;
  }
  std::size_t fan_in = in;
  for (std::size_t k = 0; k < spec.hidden.size(); ++k) {
    const auto units = static_cast<std::size_t>(spec.hidden[k]);
    f(static_cast<int>(k), Block{units, fan_in});
    fan_in = units;
  }
  f(-1, Block{out, fan_in});
}

std::string block_name(const NetworkSpec& spec, int layer) {
  if (layer < 0) return "out";
  return spec.kind == NetworkKind::lstm ? "lstm" : fmt::format("layer{}", layer + 1);
}

// out = W x + b with W (out.size() x x.size(), row-major) and b at the front of p; returns the
// parameters after them. Bias last, so that the sum is the one the docs write.
std::span<const double> affine(std::span<const double> p, std::span<const double> x,
                               std::span<double> out) {
  const std::size_t n = x.size();
  const double* b = p.data() + out.size() * n;
  for (std::size_t r = 0; r < out.size(); ++r) {
    const double* w = p.data() + r * n;
    double s = 0;
    for (std::size_t c = 0; c < n; ++c) s += w[c] * x[c];
    out[r] = s + b[r];
  }
  return p.subspan(out.size() * (n + 1));
}

void step_mlp(const Network& network, std::span<const double> input, std::span<double> output,
              std::span<double> activations) {
  std::span<const double> p = network.parameters();
  std::span<const double> a = input;
  std::size_t offset = 0;
  for (const int units : network.spec().hidden) {
    const auto layer = activations.subspan(offset, static_cast<std::size_t>(units));
    p = affine(p, a, layer);
    for (double& v : layer) v = std::tanh(v);
    a = layer;
    offset += layer.size();
  }
  affine(p, a, output);
}

double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}

// state is h then c; gates holds the 4H pre-activations, all computed from the previous h
// before h is overwritten. W's columns are read as [x; h] without copying the two together.
void step_lstm(const Network& network, std::span<const double> input, std::span<double> output,
               std::span<double> state, std::span<double> gates) {
  const auto hn = static_cast<std::size_t>(network.spec().hidden[0]);
  const auto h = state.first(hn), c = state.subspan(hn, hn);
  const std::size_t in = input.size(), cols = in + hn;
  const auto p = network.parameters();
  const double* b = p.data() + gates.size() * cols;
  for (std::size_t r = 0; r < gates.size(); ++r) {
    const double* w = p.data() + r * cols;
    double s = 0;
    for (std::size_t k = 0; k < in; ++k) s += w[k] * input[k];
    for (std::size_t k = 0; k < hn; ++k) s += w[in + k] * h[k];
    gates[r] = s + b[r];
  }
  for (std::size_t j = 0; j < hn; ++j) {
    const double i = sigmoid(gates[j]), f = sigmoid(gates[hn + j]);
    const double g = std::tanh(gates[2 * hn + j]), o = sigmoid(gates[3 * hn + j]);
    c[j] = f * c[j] + i * g;
    h[j] = o * std::tanh(c[j]);
  }
  affine(p.subspan(gates.size() * (cols + 1)), h, output);
}

}  // namespace

NetworkSpec parse_network_spec(std::string_view text) {
  const auto colon = text.find(':');
  const auto kind = text.substr(0, colon);
  NetworkSpec spec;
  if (kind == "lstm")
    spec.kind = NetworkKind::lstm;
  else if (kind != "mlp")
    bad_spec(text, fmt::format("unknown kind '{}'", kind));
  if (colon != std::string_view::npos) {
    for (auto rest = text.substr(colon + 1);;) {
      const auto comma = rest.find(',');
      const auto item = rest.substr(0, comma);
      const int size = parse_size(item);
      if (size == 0)
        bad_spec(text, item.empty()
                           ? std::string("an empty size")
                           : fmt::format("size '{}' is not an integer in [1, 4096]", item));
      spec.hidden.push_back(size);
      if (comma == std::string_view::npos) break;
      rest.remove_prefix(comma + 1);
    }
  }
  if (spec.kind == NetworkKind::lstm && spec.hidden.size() != 1)
    bad_spec(text, "an lstm has exactly one size");
  return spec;
}

std::string to_string(const NetworkSpec& spec) {
  std::string text = spec.kind == NetworkKind::lstm ? "lstm" : "mlp";
  for (std::size_t k = 0; k < spec.hidden.size(); ++k)
    text += fmt::format("{}{}", k == 0 ? ':' : ',', spec.hidden[k]);
  return text;
}

Network::Network(NetworkSpec spec, int inputs, int outputs)
    : spec_(std::move(spec)), inputs_(inputs), outputs_(outputs) {
  check_size("inputs", inputs);
  check_size("outputs", outputs);
  check_spec(spec_);
  std::size_t count = 0;
  for_each_block(spec_, inputs_, outputs_, [&](int, Block b) { count += b.size(); });
  parameters_.assign(count, 0.0);
}

void Network::set_parameters(std::span<const double> values) {
  if (values.size() != parameters_.size())
    throw Error(fmt::format("network {}: {} parameters given, but it has {}", to_string(spec_),
                            values.size(), parameters_.size()));
  // Every value is checked before any is taken: a refused vector leaves the network as it was.
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    if (!std::isfinite(v))
      throw Error(fmt::format("parameters[{}] ({}) = {} is not finite", i, parameter_name(i), v));
    if (!kNetworkWeightBounds.contains(v))
      throw Error(fmt::format("parameters[{}] ({}) = {} is outside the weight bounds [{}, {}]", i,
                              parameter_name(i), v, kNetworkWeightBounds.lower,
                              kNetworkWeightBounds.upper));
  }
  std::copy(values.begin(), values.end(), parameters_.begin());
}

std::string Network::parameter_name(std::size_t index) const {
  if (index >= parameters_.size())
    throw Error(fmt::format("parameter index {} is out of range: network {} has {} parameters",
                            index, to_string(spec_), parameters_.size()));
  std::string name;
  std::size_t start = 0;
  for_each_block(spec_, inputs_, outputs_, [&](int layer, Block b) {
    if (name.empty() && index < start + b.size()) {
      const std::size_t i = index - start, weights = b.units * b.fan_in;
      const auto prefix = block_name(spec_, layer);
      name = i < weights ? fmt::format("{}.w[{},{}]", prefix, i / b.fan_in, i % b.fan_in)
                         : fmt::format("{}.b[{}]", prefix, i - weights);
    }
    start += b.size();
  });
  return name;
}

int Network::activation_count() const {
  if (spec_.kind == NetworkKind::lstm) return 2 * spec_.hidden.at(0);
  long long count = 0;
  for (const int h : spec_.hidden) count += h;
  return static_cast<int>(count);
}

std::vector<std::string> Network::activation_names() const {
  const bool lstm = spec_.kind == NetworkKind::lstm;
  const int units = lstm ? activation_count() / 2 : activation_count();
  std::vector<std::string> names;
  for (int i = 0; i < units; ++i) names.push_back(fmt::format("unit{}", i));
  for (int i = 0; lstm && i < units; ++i) names.push_back(fmt::format("cell{}", i));
  return names;
}

NetworkRunner::NetworkRunner(const Network& network)
    : network_(&network),
      activations_(static_cast<std::size_t>(network.activation_count()), 0.0),
      scratch_(network.spec().kind == NetworkKind::lstm
                   ? 4 * static_cast<std::size_t>(network.spec().hidden.at(0))
                   : 0,
               0.0) {}

void NetworkRunner::reset() {
  std::fill(activations_.begin(), activations_.end(), 0.0);
}

void NetworkRunner::step(std::span<const double> input, std::span<double> output) {
  const Network& network = *network_;
  if (input.size() != static_cast<std::size_t>(network.inputs()) ||
      output.size() != static_cast<std::size_t>(network.outputs()))
    throw Error(fmt::format("network {} takes {} inputs and gives {} outputs, not {} and {}",
                            to_string(network.spec()), network.inputs(), network.outputs(),
                            input.size(), output.size()));
  if (network.spec().kind == NetworkKind::lstm)
    step_lstm(network, input, output, activations_, scratch_);
  else
    step_mlp(network, input, output, activations_);
}

}  // namespace ncp
