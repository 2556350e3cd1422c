// The original release's circuit files: the .bnn format (docs/circuit-format.md) and the
// .projection file beside a .bnn that holds its learned projections.
#include "ncp/circuit_io.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "circuit/circuit_text.hpp"
#include "circuit/tw_neurons.hpp"
#include "ncp/error.hpp"
#include "util/text.hpp"

namespace ncp {
namespace {

using detail::format_matrix_rows;
using detail::kTwNeurons;
using detail::LineContext;
using detail::MatrixReader;
using detail::parse_double;
using detail::split_lines;
using detail::split_words;

struct BnnSynapse {
  Synapse synapse;
  int line;
};

// Names and roles for a .bnn circuit: the TW names for the 11-neuron circuit and its 13-neuron
// parking variant (11 = linear-velocity motor neuron LIN, 12 unused); otherwise N0, N1, ...
// with roles read off the wiring.
std::vector<Neuron> bnn_neurons(int size, const std::vector<BnnSynapse>& synapses) {
  std::vector<Neuron> neurons(size);
  const bool tw_family = size == 11 || size == 13;
  std::vector<char> has_input(size), has_output(size);
  for (const auto& s : synapses) {
    has_input[s.synapse.target] = 1;
    has_output[s.synapse.source] = 1;
  }
  for (int i = 0; i < size; ++i) {
    if (tw_family && i < 11) {
      neurons[i].name = kTwNeurons[i].name;
      neurons[i].role = kTwNeurons[i].role;
    } else if (tw_family) {
      neurons[i].name = i == 11 ? "LIN" : "N12";
      neurons[i].role = i == 11 ? Role::motor : Role::inter;
    } else {
      neurons[i].name = fmt::format("N{}", i);
      neurons[i].role = !has_input[i] && has_output[i]   ? Role::sensory
                        : has_input[i] && !has_output[i] ? Role::motor
                                                         : Role::inter;
    }
  }
  return neurons;
}

class BnnParser {
 public:
  explicit BnnParser(std::string_view source) { context_.source = source; }

  Circuit parse(std::string_view text) {
    for (const auto line : split_lines(text)) {
      ++context_.line;
      const auto words = split_words(line);
      if (words.empty() || words[0].front() == '#') continue;
      statement(words);
    }
    if (size_ < 0) {
      context_.line = 0;
      context_.fail("missing 'size N' statement");
    }
    return build();
  }

 private:
  void statement(const std::vector<std::string_view>& w) {
    const auto keyword = w[0];
    if (keyword == "size") {
      expect_words(w, 2, 2);
      if (size_ >= 0) context_.fail("'size' given twice");
      const double n = number(w[1]);
      if (!(n >= 1 && n <= kMaxBnnNeurons && n == std::floor(n)))
        context_.fail(fmt::format("size must be a positive integer, got '{}'", w[1]));
      size_ = static_cast<int>(n);
      neurons_.assign(size_, Neuron{});
      return;
    }
    if (keyword == "def") {
      expect_words(w, 3, 3);
      constants_[std::string(w[1])] = number(w[2]);
      return;
    }
    if (size_ < 0) context_.fail(fmt::format("'{}' before the 'size N' statement", keyword));
    const ParameterBounds bounds;
    if (keyword == "cm" || keyword == "gleak" || keyword == "vleak" || keyword == "const") {
      expect_words(w, 3, 3);
      auto& n = neurons_[neuron_index(w[1])];
      const double v = number(w[2]);
      if (keyword == "cm") n.cm = bounded(v, bounds.cm, "cm");
      if (keyword == "gleak") n.gleak = bounded(v, bounds.gleak, "gleak");
      if (keyword == "vleak") n.vleak = bounded(v, bounds.vleak, "vleak");
      if (keyword == "const") n.held_potential = bounded(v, kHeldPotentialBounds, "const");
      return;
    }
    if (keyword == "ex" || keyword == "inh" || keyword == "gj") {
      const bool gap = keyword == "gj";
      expect_words(w, 4, gap ? 4 : 5);
      Synapse s;
      s.kind = gap ? SynapseKind::gap_junction
                   : (keyword == "ex" ? SynapseKind::excitatory : SynapseKind::inhibitory);
      s.source = neuron_index(w[1]);
      s.target = neuron_index(w[2]);
      s.weight = bounded(number(w[3]), bounds.weight, "weight");
      if (w.size() == 5) s.sigma = bounded(number(w[4]), bounds.sigma, "sigma");
      synapses_.push_back({s, context_.line});
      return;
    }
    context_.fail(fmt::format("unknown statement '{}'", keyword));
  }

  Circuit build() {
    Circuit circuit;
    auto named = bnn_neurons(size_, synapses_);
    for (int i = 0; i < size_; ++i) {
      neurons_[i].name = named[i].name;
      neurons_[i].role = named[i].role;
      circuit.add_neuron(neurons_[i]);
    }
    for (const auto& s : synapses_) {
      context_.line = s.line;
      try {
        circuit.add_synapse(s.synapse);
      } catch (const Error& e) {
        context_.fail(e.what());
      }
    }
    return circuit;
  }

  void expect_words(const std::vector<std::string_view>& w, std::size_t min, std::size_t max) {
    if (w.size() < min || w.size() > max)
      context_.fail(fmt::format(
          "'{}' takes {} values, got {}", w[0],
          min == max ? fmt::format("{}", min - 1) : fmt::format("{} to {}", min - 1, max - 1),
          w.size() - 1));
  }

  double number(std::string_view word) {
    if (auto v = parse_double(word)) return *v;
    if (auto it = constants_.find(std::string(word)); it != constants_.end()) return it->second;
    context_.fail(fmt::format("'{}' is not a number or a defined constant", word));
  }

  int neuron_index(std::string_view word) {
    const double v = number(word);
    // Checked as a double: a value outside int's range must never reach the conversion.
    if (!(v >= 0 && v < size_ && v == std::floor(v)))
      context_.fail(fmt::format("neuron index '{}' must be an integer in 0..{}", word, size_ - 1));
    return static_cast<int>(v);
  }

  double bounded(double v, Bounds b, std::string_view what) {
    if (!b.contains(v))
      context_.fail(fmt::format("{} {} is outside [{}, {}]", what, v, b.lower, b.upper));
    return v;
  }

  LineContext context_;
  int size_ = -1;
  std::vector<Neuron> neurons_;
  std::vector<BnnSynapse> synapses_;
  std::map<std::string, double> constants_;
};

}  // namespace

// The original's .projection text: `w_in ROWS COLS` and `w_out ROWS COLS` blocks.
Projection parse_projection(std::string_view text, std::string_view source) {
  LineContext context{source, 0};
  Projection projection;
  MatrixReader matrix;
  for (const auto raw : split_lines(text)) {
    ++context.line;
    const auto words = split_words(raw.substr(0, raw.find('#')));
    if (words.empty()) continue;
    if (matrix.reading()) {
      matrix.row(words, context);
      continue;
    }
    if (words.size() != 3 || (words[0] != "w_in" && words[0] != "w_out"))
      context.fail("expected 'w_in ROWS COLS' or 'w_out ROWS COLS' and then ROWS rows");
    matrix.start(words[0] == "w_in" ? projection.input : projection.output, words[1], words[2],
                 words[0], context);
  }
  matrix.require_complete(context);
  if (projection.empty()) context.fail("no 'w_in' or 'w_out' matrix");
  return projection;
}

Circuit parse_bnn(std::string_view text, std::string_view source) {
  return BnnParser(source).parse(text);
}

std::string format_bnn(const Circuit& circuit) {
  // What the reader takes (BnnParser's `size`): a file it would refuse is never written.
  if (circuit.size() < 1 || circuit.size() > kMaxBnnNeurons)
    throw Error(fmt::format("a .bnn file holds 1 to {} neurons; this circuit has {}",
                            kMaxBnnNeurons, circuit.size()));
  std::string out = "# written by ncp; neurons:";
  for (int i = 0; i < circuit.size(); ++i)
    out += fmt::format(" {}={}", i, circuit.neurons()[i].name);
  out += fmt::format("\nsize {}\n", circuit.size());
  for (int i = 0; i < circuit.size(); ++i) {
    const auto& n = circuit.neurons()[i];
    out += fmt::format("cm {} {}\ngleak {} {}\nvleak {} {}\n", i, n.cm, i, n.gleak, i, n.vleak);
    if (n.held_potential) out += fmt::format("const {} {}\n", i, *n.held_potential);
  }
  for (const auto& s : circuit.synapses()) {
    if (s.is_chemical())
      out += fmt::format("{} {} {} {} {}\n", s.kind == SynapseKind::excitatory ? "ex" : "inh",
                         s.source, s.target, s.weight, s.sigma);
    else
      out += fmt::format("gj {} {} {}\n", s.source, s.target, s.weight);
  }
  return out;
}

std::string format_projection(const Projection& projection) {
  std::string out = "# written by ncp: w_in (observation x inputs), w_out (outputs x actions)\n";
  for (const auto& [m, which] :
       {std::pair{&projection.input, "w_in"}, std::pair{&projection.output, "w_out"}})
    if (!m->empty())
      out += fmt::format("{} {} {}\n", which, m->rows, m->cols) + format_matrix_rows(*m);
  return out;
}

}  // namespace ncp
