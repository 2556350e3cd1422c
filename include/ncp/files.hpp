#pragma once
// Whole text files, read with a size bound and written atomically.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace ncp {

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
