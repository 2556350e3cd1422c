#pragma once
// Baseline policies to compare circuits with (the original release's other_nn_architectures):
// small neural networks whose weights are one flat vector, the shape the trainer searches. A
// network knows nothing of tasks or environments: it maps `inputs` numbers to `outputs`
// numbers (ncp/trainable.hpp connects it to a task's channels).
#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ncp/types.hpp"

namespace ncp {

enum class NetworkKind { mlp, lstm };

// mlp: tanh hidden layers of the given sizes (none: a linear map), then a linear output layer.
// lstm: one LSTM layer of hidden[0] units (gates i, f, g, o as Hochreiter & Schmidhuber with a
// forget gate), then a linear output layer reading its h.
struct NetworkSpec {
  NetworkKind kind = NetworkKind::mlp;
  std::vector<int> hidden;
  bool operator==(const NetworkSpec&) const = default;
};

// "mlp" (linear), "mlp:8", "mlp:32,32", "lstm:8". Throws ncp::Error quoting the text and saying
// what is accepted: an unknown kind, a size that is not an integer in [1, 4096], an lstm without
// exactly one size.
NetworkSpec parse_network_spec(std::string_view text);
std::string to_string(const NetworkSpec& spec);  // parse_network_spec(to_string(s)) == s

// Every weight lies in these bounds (the trainer clips to them).
inline constexpr Bounds kNetworkWeightBounds{-100.0, 100.0};

class Network {
 public:
  Network() = default;
  // All weights zero. Throws ncp::Error when inputs or outputs is below 1 or above 4096.
  Network(NetworkSpec spec, int inputs, int outputs);

  const NetworkSpec& spec() const { return spec_; }
  int inputs() const { return inputs_; }
  int outputs() const { return outputs_; }
  // Parameter order (docs/network-format.md): mlp, layer by layer (hidden layers, then the
  // output): the weight matrix row-major (rows = the layer's units, columns = its inputs), then
  // the biases. lstm: W (4H rows in gate order i, f, g, o; columns: the inputs, then the previous
  // h), the 4H biases, then the output layer's matrix (outputs x H) and biases.
  std::size_t parameter_count() const { return parameters_.size(); }
  std::span<const double> parameters() const { return parameters_; }
  // Throws ncp::Error when the size differs or a value is not finite or outside
  // kNetworkWeightBounds.
  void set_parameters(std::span<const double> values);
  std::string parameter_name(std::size_t index) const;  // "layer1.w[2,0]", "lstm.b[5]", "out.b[0]"
  // Hidden units a step leaves behind (what a trace shows in place of potentials): mlp the
  // activations of every hidden layer in order; lstm h then c.
  int activation_count() const;
  // Their names, the columns of `ncp trace`: "unit0".. (lstm: h as "unit0".., then c as
  // "cell0"..).
  std::vector<std::string> activation_names() const;

 private:
  NetworkSpec spec_;
  int inputs_ = 0, outputs_ = 0;
  std::vector<double> parameters_;
};

// One network run step by step: its recurrent state (lstm) and scratch. Allocation-free step.
class NetworkRunner {
 public:
  explicit NetworkRunner(const Network& network);  // keeps a reference: the network must outlive it
  void reset();                                    // lstm: h = c = 0
  // output = the network of input; input.size() == inputs(), output.size() == outputs().
  void step(std::span<const double> input, std::span<double> output);
  std::span<const double> activations() const { return activations_; }

 private:
  const Network* network_;
  std::vector<double> activations_, scratch_;
};

// Network files (docs/network-format.md): JSON with "format": "ncp-network", "version": 1,
// "kind", "hidden", "inputs", "outputs", "parameters" and an optional "comment".
std::string network_text(const Network& network, std::string_view comment = {});
// Throws ncp::Error naming `source` and the field for anything malformed.
Network parse_network(std::string_view text, std::string_view source);
void save_network(const Network& network, const std::filesystem::path& path,
                  std::string_view comment = {});  // atomically
Network load_network(const std::filesystem::path& path);
// Whether `text` looks like a network file rather than a circuit (.ncp or .bnn): its first
// character other than white space is '{'.
bool is_network_text(std::string_view text);

}  // namespace ncp
