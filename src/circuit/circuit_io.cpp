// ncp's own circuit format (docs/circuit-format.md), and circuits loaded and saved in either
// format (the original's .bnn: bnn_io.cpp) or taken from the built-in ones.
#include "ncp/circuit_io.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <system_error>

#include "circuit/circuit_text.hpp"
#include "ncp/error.hpp"
#include "util/embedded.hpp"
#include "util/text.hpp"

namespace ncp {
namespace {

using detail::add_projection;
using detail::format_matrix_rows;
using detail::LineContext;
using detail::MatrixReader;
using detail::parse_double;
using detail::split_lines;
using detail::split_words;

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

CircuitFormat format_from_path(const std::filesystem::path& path) {
  return path.extension() == ".bnn" ? CircuitFormat::bnn : CircuitFormat::ncp;
}

Circuit load_circuit(std::string_view path_or_name) {
  const std::filesystem::path path(path_or_name);
  std::error_code ec;
  // A directory never shadows a built-in of its name (a folder "tw" beside the user's runs).
  const bool directory = std::filesystem::is_directory(path, ec);
  if (!directory && std::filesystem::exists(path, ec)) {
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
  if (directory)
    throw Error(fmt::format("{}: is a directory, not a circuit file (built-ins: {})", path_or_name,
                            fmt::join(builtin_circuit_names(), ", ")));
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
