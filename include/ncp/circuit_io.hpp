#pragma once
// Circuit files: ncp's own named format (docs/circuit-format.md) and the original `.bnn`.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "ncp/circuit.hpp"

namespace ncp {

enum class CircuitFormat { ncp, bnn };

// The most neurons a .bnn file holds (its `size`), read or written.
inline constexpr int kMaxBnnNeurons = 100000;

// `source` names the input in error messages ("FILE:LINE: what is wrong").
Circuit parse_ncp(std::string_view text, std::string_view source);
Circuit parse_bnn(std::string_view text, std::string_view source);
std::string format_ncp(const Circuit& circuit);
std::string format_bnn(const Circuit& circuit);

CircuitFormat format_from_path(const std::filesystem::path& path);
// A path, or the name of a built-in circuit ("tw", "parking", "parking-4dof").
Circuit load_circuit(std::string_view path_or_name);
void save_circuit(const Circuit& circuit, const std::filesystem::path& path);

// The largest text file (circuit, task, trace, table) ncp reads.
inline constexpr std::size_t kMaxTextFileBytes = std::size_t{64} << 20;  // 64 MiB
// The whole file; refuses directories, devices, FIFOs and sockets (never blocks or reads
// forever) and files over kMaxTextFileBytes, with a message naming the file.
std::string read_text_file(const std::filesystem::path& path);
// Writes via a uniquely named temporary file beside the target and a rename, so readers never
// see a half-written file and concurrent writers never collide. A symlinked target is written
// through (the link stays); an existing target that is not a regular file (device, FIFO,
// directory) is refused; on any failure the temporary file is removed and the target is left
// as it was (docs/guarantees.md).
void write_text_file_atomically(const std::filesystem::path& path, std::string_view text);

}  // namespace ncp
