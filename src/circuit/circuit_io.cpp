#include "ncp/circuit_io.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <system_error>

#include "circuit/tw_neurons.hpp"
#include "ncp/error.hpp"
#include "util/embedded.hpp"
#include "util/text.hpp"

namespace ncp {
namespace {

using detail::parse_double;
using detail::split_lines;
using detail::split_words;

// Reports errors as "SOURCE:LINE: message".
struct LineContext {
  std::string_view source;
  int line = 0;
  [[noreturn]] void fail(const std::string& message) const {
    throw Error(fmt::format("{}:{}: {}", source, line, message));
  }
};

// --- projection matrices ------------------------------------------------------------------

// A matrix given as a header statement `KEYWORD ... ROWS COLS` and then ROWS lines of COLS
// numbers each: the `projection` statements of .ncp files and the `w_in`/`w_out` blocks of the
// original's .projection files.
class MatrixReader {
 public:
  bool reading() const { return remaining_ > 0; }

  void start(Matrix& target, std::string_view rows, std::string_view cols, std::string_view what,
             const LineContext& context) {
    const auto r = detail::parse_integer(rows);
    const auto c = detail::parse_integer(cols);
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
    if (!detail::parse_double(words[0]))  // a statement where a row should be
      context.fail(fmt::format("{}: {} of its {} rows are missing before '{}'", what_, remaining_,
                               target_->rows, words[0]));
    if (static_cast<int>(words.size()) != target_->cols)
      context.fail(fmt::format("{}: row {} has {} numbers, expected {}", what_,
                               target_->rows - remaining_ + 1, words.size(), target_->cols));
    const Bounds bounds = ParameterBounds{}.projection;
    for (const auto word : words) {
      const auto v = detail::parse_double(word);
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

void add_projection(Circuit& circuit, Projection projection, const LineContext& context) {
  try {
    circuit.set_projection(std::move(projection));
  } catch (const Error& e) {
    context.fail(e.what());
  }
}

std::string format_matrix_rows(const Matrix& m) {
  std::string out;
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) out += fmt::format("{}{}", c ? " " : "  ", m.at(r, c));
    out += '\n';
  }
  return out;
}

// --- the original .bnn format ----------------------------------------------------------

using detail::kTwNeurons;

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

// --- ncp's own format --------------------------------------------------------------------

class NcpParser {
 public:
  explicit NcpParser(std::string_view source) { context_.source = source; }

  Circuit parse(std::string_view text) {
    for (const auto raw : split_lines(text)) {
      ++context_.line;
      const auto line = raw.substr(0, raw.find('#'));
      const auto words = split_words(line);
      if (words.empty()) continue;
      if (!seen_header_) {
        if (words.size() != 2 || words[0] != "ncp-circuit" || words[1] != "1")
          context_.fail("the first statement must be 'ncp-circuit 1'");
        seen_header_ = true;
        continue;
      }
      if (matrix_.reading()) {
        matrix_.row(words, context_);
        continue;
      }
      try {
        statement(words);
      } catch (const Error& e) {
        if (std::string_view(e.what()).starts_with(context_.source)) throw;
        context_.fail(e.what());
      }
    }
    if (!seen_header_) {
      context_.line = 0;
      context_.fail("empty circuit file (expected 'ncp-circuit 1')");
    }
    matrix_.require_complete(context_);
    if (circuit_.size() == 0) {
      context_.line = 0;
      context_.fail("the circuit has no neurons");
    }
    if (!projection_.empty()) add_projection(circuit_, std::move(projection_), context_);
    return std::move(circuit_);
  }

 private:
  using Words = std::vector<std::string_view>;

  void statement(const Words& w) {
    if (w[0] == "name") {
      if (w.size() != 2) context_.fail("'name' takes one word");
      circuit_.name = w[1];
    } else if (w[0] == "neuron") {
      neuron(w);
    } else if (w[0] == "excitatory" || w[0] == "inhibitory" || w[0] == "gap_junction") {
      synapse(w);
    } else if (w[0] == "projection") {
      if (w.size() != 4 || (w[1] != "input" && w[1] != "output"))
        context_.fail("expected 'projection input|output ROWS COLS' and then ROWS rows");
      matrix_.start(w[1] == "input" ? projection_.input : projection_.output, w[2], w[3],
                    fmt::format("projection {}", w[1]), context_);
    } else {
      context_.fail(fmt::format("unknown statement '{}'", w[0]));
    }
  }

  void neuron(const Words& w) {
    if (w.size() < 3) context_.fail("expected 'neuron NAME ROLE [cm=V] [gleak=V] [vleak=V]'");
    Neuron n;
    n.name = w[1];
    auto role = parse_role(w[2]);
    if (!role)
      context_.fail(fmt::format("unknown role '{}' (sensory, inter, command, motor)", w[2]));
    n.role = *role;
    const ParameterBounds b;
    for (std::size_t i = 3; i < w.size(); ++i) {
      const auto [key, value] = key_value(w[i]);
      if (key == "cm")
        n.cm = bounded(value, b.cm, key);
      else if (key == "gleak")
        n.gleak = bounded(value, b.gleak, key);
      else if (key == "vleak")
        n.vleak = bounded(value, b.vleak, key);
      else if (key == "hold")
        n.held_potential = bounded(value, kHeldPotentialBounds, key);
      else
        context_.fail(fmt::format("unknown neuron attribute '{}' (cm, gleak, vleak, hold)", key));
    }
    circuit_.add_neuron(std::move(n));
  }

  void synapse(const Words& w) {
    const bool gap = w[0] == "gap_junction";
    if (w.size() < 4)
      context_.fail(
          fmt::format("expected '{} SOURCE TARGET w=V{}'", w[0], gap ? "" : " [sigma=V]"));
    Synapse s;
    s.kind = gap ? SynapseKind::gap_junction
                 : (w[0] == "excitatory" ? SynapseKind::excitatory : SynapseKind::inhibitory);
    s.source = circuit_.find_or_throw(w[1]);
    s.target = circuit_.find_or_throw(w[2]);
    bool has_weight = false;
    const ParameterBounds b;
    for (std::size_t i = 3; i < w.size(); ++i) {
      const auto [key, value] = key_value(w[i]);
      if (key == "w") {
        s.weight = bounded(value, b.weight, key);
        has_weight = true;
      } else if (key == "sigma" && !gap) {
        s.sigma = bounded(value, b.sigma, key);
      } else {
        context_.fail(fmt::format("unknown {} attribute '{}'", w[0], key));
      }
    }
    if (!has_weight) context_.fail(fmt::format("{} {} {}: missing w=V", w[0], w[1], w[2]));
    circuit_.add_synapse(s);
  }

  std::pair<std::string_view, double> key_value(std::string_view word) {
    const auto eq = word.find('=');
    if (eq == std::string_view::npos || eq == 0)
      context_.fail(fmt::format("expected KEY=VALUE, got '{}'", word));
    const auto value = parse_double(word.substr(eq + 1));
    if (!value) context_.fail(fmt::format("'{}' is not a number", word.substr(eq + 1)));
    return {word.substr(0, eq), *value};
  }

  double bounded(double v, Bounds b, std::string_view what) {
    if (!b.contains(v))
      context_.fail(fmt::format("{} {} is outside [{}, {}]", what, v, b.lower, b.upper));
    return v;
  }

  LineContext context_;
  bool seen_header_ = false;
  Circuit circuit_;
  Projection projection_;
  MatrixReader matrix_;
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

Circuit parse_ncp(std::string_view text, std::string_view source) {
  return NcpParser(source).parse(text);
}

std::string format_ncp(const Circuit& circuit) {
  // The reader takes the name as one word, up to a comment.
  if (circuit.name.find_first_of(" \t\r\n#") != std::string::npos)
    throw Error(fmt::format(
        "circuit name '{}' cannot be written to a circuit file (no spaces or '#')", circuit.name));
  std::string out = "ncp-circuit 1\n";
  if (!circuit.name.empty()) out += fmt::format("name {}\n", circuit.name);
  for (const auto& n : circuit.neurons()) {
    out += fmt::format("neuron {} {} cm={} gleak={} vleak={}", n.name, to_string(n.role), n.cm,
                       n.gleak, n.vleak);
    if (n.held_potential) out += fmt::format(" hold={}", *n.held_potential);
    out += '\n';
  }
  for (const auto& s : circuit.synapses()) {
    const auto& from = circuit.neurons()[s.source].name;
    const auto& to = circuit.neurons()[s.target].name;
    if (s.is_chemical())
      out +=
          fmt::format("{} {} {} w={} sigma={}\n", to_string(s.kind), from, to, s.weight, s.sigma);
    else
      out += fmt::format("gap_junction {} {} w={}\n", from, to, s.weight);
  }
  const auto& p = circuit.projection();
  for (const auto& [m, which] : {std::pair{&p.input, "input"}, std::pair{&p.output, "output"}})
    if (!m->empty())
      out += fmt::format("projection {} {} {}\n", which, m->rows, m->cols) + format_matrix_rows(*m);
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

CircuitFormat format_from_path(const std::filesystem::path& path) {
  return path.extension() == ".bnn" ? CircuitFormat::bnn : CircuitFormat::ncp;
}

Circuit load_circuit(std::string_view path_or_name) {
  const std::filesystem::path path(path_or_name);
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    const auto text = read_text_file(path);
    if (format_from_path(path) == CircuitFormat::ncp) return parse_ncp(text, path.string());
    Circuit circuit = parse_bnn(text, path.string());
    // The original kept a circuit's projections in an .npz beside its .bnn.
    const auto beside = projection_path(path);
    if (std::filesystem::exists(beside, ec)) {
      const std::string source = beside.string();
      add_projection(circuit, parse_projection(read_text_file(beside), source), {source, 0});
    }
    return circuit;
  }
  const std::string file = fmt::format("circuits/{}.ncp", path_or_name);
  for (const auto& embedded : detail::embedded_files())
    if (embedded.path == file) return parse_ncp({embedded.data, embedded.size}, file);
  throw Error(fmt::format("{}: no such circuit file or built-in circuit (built-ins: {})",
                          path_or_name, fmt::join(builtin_circuit_names(), ", ")));
}

std::vector<std::string> builtin_circuit_names() {
  std::vector<std::string> names;
  for (const auto& file : detail::embedded_files()) {
    const std::string_view p = file.path;
    if (p.starts_with("circuits/") && p.ends_with(".ncp"))
      names.emplace_back(p.substr(9, p.size() - 13));
  }
  return names;
}

std::filesystem::path projection_path(const std::filesystem::path& bnn_path) {
  auto path = bnn_path;
  return path.replace_extension(".projection");
}

void save_circuit(const Circuit& circuit, const std::filesystem::path& path) {
  if (format_from_path(path) == CircuitFormat::ncp) {
    write_text_file_atomically(path, format_ncp(circuit));
    return;
  }
  const auto bnn = format_bnn(circuit);  // throws before anything is written
  if (!circuit.projection().empty())
    write_text_file_atomically(projection_path(path), format_projection(circuit.projection()));
  write_text_file_atomically(path, bnn);
}

}  // namespace ncp
