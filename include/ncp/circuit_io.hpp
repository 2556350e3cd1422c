#pragma once
// Circuit files: ncp's own named format (docs/circuit-format.md) and the original `.bnn`.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/files.hpp"  // read_text_file, write_text_file_atomically

namespace ncp {

enum class CircuitFormat { ncp, bnn };

// The most neurons a .bnn file holds (its `size`), read or written.
inline constexpr int kMaxBnnNeurons = 100000;
// The largest projection matrix a circuit file holds.
inline constexpr long long kMaxProjectionSide = 100000;
inline constexpr long long kMaxProjectionEntries = 4'000'000;

// `source` names the input in error messages ("FILE:LINE: what is wrong").
Circuit parse_ncp(std::string_view text, std::string_view source);
Circuit parse_bnn(std::string_view text, std::string_view source);
std::string format_ncp(const Circuit& circuit);
std::string format_bnn(const Circuit& circuit);
// The original's projections as text (`w_in ROWS COLS`, `w_out ROWS COLS`, each followed by
// its rows; docs/circuit-format.md), read beside a .bnn file of the same stem.
Projection parse_projection(std::string_view text, std::string_view source);
std::string format_projection(const Projection& projection);
std::filesystem::path projection_path(
    const std::filesystem::path& bnn_path);  // X.bnn -> X.projection

CircuitFormat format_from_path(const std::filesystem::path& path);
// A path, or the name of a built-in circuit ("tw", "parking", "parking-4dof"). A .bnn file
// brings the projection of a .projection file beside it, if there is one.
Circuit load_circuit(std::string_view path_or_name);
// The names load_circuit() knows without a file ("tw", "trained-mountaincar-gym", ...).
std::vector<std::string> builtin_circuit_names();
// A .bnn path also gets the circuit's projection, if it has one, in a .projection beside it.
void save_circuit(const Circuit& circuit, const std::filesystem::path& path);

}  // namespace ncp
