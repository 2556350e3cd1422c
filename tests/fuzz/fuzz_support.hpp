#pragma once
// Shared checks of the libFuzzer harnesses (tests/fuzz/README.md). A failed check prints what
// was wrong and aborts, which libFuzzer reports as a crash and saves the input.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"

namespace ncp::fuzz {

[[noreturn]] inline void fail(std::string_view what, std::string_view detail = {}) {
  std::fprintf(stderr, "fuzz check failed: %.*s\n%.*s\n", static_cast<int>(what.size()),
               what.data(), static_cast<int>(detail.size()), detail.data());
  std::abort();
}

inline void check(bool ok, std::string_view what, std::string_view detail = {}) {
  if (!ok) fail(what, detail);
}

// With NCP_FUZZ_VERBOSE set, each input's outcome ("accepted" or the rejection) is printed:
// `NCP_FUZZ_VERBOSE=1 build-fuzz/fuzz/fuzz_ncp FILE...` shows what a corpus exercises.
inline void note(std::string_view outcome) {
  static const bool verbose = std::getenv("NCP_FUZZ_VERBOSE") != nullptr;
  if (verbose)
    std::fprintf(stderr, "fuzz: %.*s\n", static_cast<int>(outcome.size()), outcome.data());
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// A rejection: one line of printable text that begins with one of `prefixes` (the input's
// name, "NAME:LINE: ..." or "NAME: ...") and says something after it.
inline void check_rejection(const Error& e, std::initializer_list<std::string_view> prefixes) {
  const std::string_view message = e.what();
  note(message);
  for (const unsigned char c : message)
    check(c >= 0x20 && c != 0x7f, "a rejection message must be one printable line",
          std::string(message));
  bool named = false;
  for (const auto prefix : prefixes)
    named = named || (message.starts_with(prefix) && message.size() > prefix.size() + 2);
  check(named, "a rejection message must name the input", std::string(message));
}

inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

inline bool same_bits(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!same_bits(a[i], b[i])) return false;
  return true;
}

// An accepted circuit: every parameter finite and in its bounds, held potentials in theirs,
// the wiring valid.
inline void check_circuit(const Circuit& c) {
  for (const double v : c.parameters()) check(std::isfinite(v), "a parameter is not finite");
  check(c.first_out_of_bounds().empty(), "a parameter is out of bounds", c.first_out_of_bounds());
  for (const auto& n : c.neurons()) {
    check(!n.name.empty(), "an empty neuron name");
    if (n.held_potential)
      check(kHeldPotentialBounds.contains(*n.held_potential), "a held potential out of bounds");
  }
  for (const auto& s : c.synapses()) {
    check(s.source >= 0 && s.source < c.size() && s.target >= 0 && s.target < c.size(),
          "a synapse to no neuron");
    check(c.neurons()[s.target].role != Role::sensory, "a synapse onto a sensory neuron");
  }
}

// Everything a circuit file records, bit for bit (names, roles, wiring, values).
inline bool same_circuit(const Circuit& a, const Circuit& b, bool names_and_roles = true) {
  if (a.size() != b.size() || a.synapses().size() != b.synapses().size()) return false;
  for (const auto& [x, y] : {std::pair{&a.projection().input, &b.projection().input},
                             std::pair{&a.projection().output, &b.projection().output}})
    if (x->rows != y->rows || x->cols != y->cols) return false;
  if (!same_bits(a.parameters(), b.parameters())) return false;
  for (int i = 0; i < a.size(); ++i) {
    const auto& x = a.neurons()[i];
    const auto& y = b.neurons()[i];
    if (names_and_roles && (x.name != y.name || x.role != y.role)) return false;
    if (x.held_potential.has_value() != y.held_potential.has_value()) return false;
    if (x.held_potential && !same_bits(*x.held_potential, *y.held_potential)) return false;
  }
  for (std::size_t i = 0; i < a.synapses().size(); ++i) {
    const auto& x = a.synapses()[i];
    const auto& y = b.synapses()[i];
    if (x.source != y.source || x.target != y.target || x.kind != y.kind) return false;
  }
  return true;
}

// Circuits this large are still checked, but not round-tripped (a 12-byte `size 100000` would
// make every execution take a second).
inline constexpr int kRoundTripNeurons = 2000;

// format_ncp then parse_ncp gives the same circuit and the same text again.
inline void check_ncp_round_trip(const Circuit& c) {
  const auto text = format_ncp(c);
  Circuit back;
  try {
    back = parse_ncp(text, "round-trip.ncp");
  } catch (const Error& e) {
    fail("a circuit ncp wrote cannot be read back", e.what());
  }
  check(same_circuit(c, back), "the .ncp round trip changed the circuit", text);
  check(back.name == c.name, "the .ncp round trip changed the circuit's name", text);
  check(format_ncp(back) == text, "the .ncp round trip changed the text", text);
}

// format_bnn then parse_bnn gives the same values and wiring (the .bnn format has no names;
// its reader names and assigns roles by size and wiring). The TW-sized circuits (11 and 13
// neurons) get the TW roles, which a circuit with a synapse onto neuron 0 cannot have: such
// a circuit is refused with a clear message.
inline void check_bnn_round_trip(const Circuit& c) {
  const auto text = format_bnn(c);
  Circuit back;
  try {
    back = parse_bnn(text, "round-trip.bnn");
  } catch (const Error& e) {
    check(c.size() == 11 || c.size() == 13, "a circuit ncp wrote as .bnn cannot be read back",
          std::string(e.what()) + "\n" + text);
    check_rejection(e, {"round-trip.bnn:"});
    return;
  }
  // A .bnn file keeps its projection in the .projection file beside it (circuit_io.hpp).
  if (!c.projection().empty())
    back.set_projection(
        parse_projection(format_projection(c.projection()), "round-trip.projection"));
  check(same_circuit(c, back, false), "the .bnn round trip changed the circuit", text);
  // The first line is a comment naming the neurons, which the reader does not keep.
  const auto body = [](const std::string& t) { return t.substr(t.find('\n')); };
  check(body(format_bnn(back)) == body(text), "the .bnn round trip changed the text", text);
}

}  // namespace ncp::fuzz
