#pragma once
// The circuit model: named neurons with roles, chemical synapses and gap junctions
// (model.md). Parameters are exposed as one flat vector for the trainer.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "ncp/types.hpp"

namespace ncp {

// Supplementary Tables S2/S4.
struct ParameterBounds {
  Bounds weight{0.0, 3.0};
  Bounds sigma{0.05, 0.5};
  Bounds vleak{-90.0, 0.0};
  Bounds gleak{0.05, 5.0};
  Bounds cm{0.001, 1.0};
  // Projection entries are unbounded in the original; a finite bound keeps every product
  // with an observation finite.
  Bounds projection{-1e6, 1e6};
  Bounds of(ParameterKind kind) const;
};

// A dense matrix, row-major: entry (r, c) is values[r * cols + c].
struct Matrix {
  int rows = 0;
  int cols = 0;
  std::vector<double> values;
  bool empty() const { return values.empty(); }
  double at(int row, int col) const { return values[static_cast<std::size_t>(row) * cols + col]; }
  bool operator==(const Matrix&) const = default;
};

// Learned linear maps between an environment's vectors and the circuit's channels (the
// original's HalfCheetah): `input` (observation size x inputs) projects the observation onto
// inputs a sensory channel can read, `output` (outputs x action size) maps the motor channels'
// outputs onto the actions. Either may be empty. Their entries are trainable parameters.
struct Projection {
  Matrix input;
  Matrix output;
  bool empty() const { return input.empty() && output.empty(); }
  bool operator==(const Projection&) const = default;
};

inline constexpr double kRestPotential = -70.0;  // every neuron starts an episode here
// A held (`hold=` / `const`) potential, in mV: finite and far beyond any physiological value,
// so that no current computed from it overflows.
inline constexpr Bounds kHeldPotentialBounds{-1e4, 1e4};
inline constexpr double kSynapseMu = -40.0;
inline constexpr double kExcitatoryReversal = 0.0;
inline constexpr double kInhibitoryReversal = -90.0;

struct Neuron {
  std::string name;
  Role role = Role::inter;
  double cm = 0.05;
  double gleak = 1.0;
  double vleak = -70.0;
  std::optional<double> held_potential;  // `const` neurons of the original format; mV, bounded
                                         // by kHeldPotentialBounds
};

struct Synapse {
  int source = 0;
  int target = 0;
  SynapseKind kind = SynapseKind::excitatory;
  double weight = 0.0;
  double sigma = 0.1;  // unused for gap junctions
  bool is_chemical() const { return kind != SynapseKind::gap_junction; }
  double reversal() const {
    return kind == SynapseKind::excitatory ? kExcitatoryReversal : kInhibitoryReversal;
  }
};

struct ParameterInfo {
  ParameterKind kind;
  Bounds bounds;
  int neuron = -1;   // for vleak, gleak, cm
  int synapse = -1;  // for weight, sigma
  int entry = -1;    // for projection: index into input.values, then output.values
};

class Circuit {
 public:
  Circuit() = default;

  // Both throw ncp::Error on a name that is a duplicate or not valid (is_valid_neuron_name), an
  // unknown index, a duplicate or invalid synapse, or a value that is not finite or has the
  // wrong sign (cm and sigma must be positive, gleak and weights at least 0).
  int add_neuron(Neuron neuron);
  int add_synapse(Synapse synapse);

  const std::vector<Neuron>& neurons() const { return neurons_; }
  const std::vector<Synapse>& synapses() const { return synapses_; }
  // Edits that keep the circuit valid (the wiring, roles and kinds are fixed once added). All
  // throw ncp::Error on an unknown index, a non-finite value or a duplicate or invalid name.
  void set_neuron_value(int neuron, double Neuron::*field, double value);     // cm, gleak, vleak
  void set_synapse_value(int synapse, double Synapse::*field, double value);  // weight, sigma
  void set_held_potential(int neuron, std::optional<double> potential);
  void rename_neuron(int neuron, std::string new_name);
  // Throws ncp::Error unless each matrix has rows * cols finite entries within
  // bounds().projection (an empty matrix: 0 x 0).
  void set_projection(Projection projection);
  const Projection& projection() const { return projection_; }
  int size() const { return static_cast<int>(neurons_.size()); }
  std::optional<int> find(std::string_view name) const;
  int find_or_throw(std::string_view name) const;
  std::vector<int> neurons_with_role(Role role) const;

  const ParameterBounds& bounds() const { return bounds_; }

  // The flat parameter vector: per synapse its weight (and sigma if chemical), then per
  // neuron vleak, gleak, cm, then the projection's entries (input, then output, row-major).
  // The wiring, polarities and the projection's shape are not parameters.
  std::vector<ParameterInfo> parameter_layout() const;
  std::vector<double> parameters() const;
  void set_parameters(std::span<const double> values);
  std::size_t parameter_count() const;

  // First parameter out of its bounds, as "what: value" (empty when all are inside).
  std::string first_out_of_bounds() const;

  std::string name;  // free text, e.g. "tw"

 private:
  struct NameHash {
    using is_transparent = void;
    std::size_t operator()(std::string_view text) const {
      return std::hash<std::string_view>{}(text);
    }
  };
  static std::uint64_t pair_key(const Synapse& synapse);

  std::vector<Neuron> neurons_;
  std::vector<Synapse> synapses_;
  // Name -> index and one key per wired pair, so adding, finding and the duplicate checks take
  // constant time: a 100,000-neuron circuit loads in linear time.
  std::unordered_map<std::string, int, NameHash, std::equal_to<>> index_;
  std::unordered_set<std::uint64_t> pairs_;
  ParameterBounds bounds_;
  Projection projection_;
};

// A neuron name every file format can carry and read back: 1 to 64 characters, each a letter,
// digit or one of _ - . : + ( ) [ ] / @ (names are words in .ncp files, column headers in
// trace CSVs and strings in task files). Circuit refuses any other name.
inline constexpr std::size_t kMaxNeuronName = 64;
bool is_valid_neuron_name(std::string_view name);
// Why `name` is not valid ("" when it is), quoting it with its bytes escaped.
std::string neuron_name_problem(std::string_view name);

std::string_view to_string(Role role);
std::string_view to_string(SynapseKind kind);
std::string_view to_string(ParameterKind kind);
std::optional<Role> parse_role(std::string_view text);

}  // namespace ncp
