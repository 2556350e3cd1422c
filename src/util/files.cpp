// Whole text files: bounded reads, atomic writes (docs/guarantees.md).
#include "ncp/files.hpp"

#include <fmt/format.h>

#include <atomic>
#include <cerrno>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ncp/error.hpp"

namespace ncp {
namespace {

std::string error_text(int error) {
  return std::error_code(error, std::generic_category()).message();
}

// The file a write to `path` must replace: `path` itself, or the end of its chain of symbolic
// links (which may not exist yet), so that the links keep pointing at the new content.
std::filesystem::path resolve_symlinks(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  constexpr int kMaxLinks = 40;  // as the kernel's ELOOP limit
  fs::path current = path;
  for (int hops = 0;; ++hops) {
    struct stat st {};
    if (::lstat(current.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return current;
    if (hops == kMaxLinks)
      throw Error(
          fmt::format("{}: cannot write file (too many levels of symbolic links)", path.string()));
    std::error_code ec;
    const fs::path target = fs::read_symlink(current, ec);
    if (ec) throw Error(fmt::format("{}: cannot write file ({})", path.string(), ec.message()));
    current = target.is_absolute() ? target : current.parent_path() / target;
  }
}

// Creates a temporary file beside `target` with a name no other writer (thread or process)
// uses at the same time: O_EXCL guarantees it; the pid and a counter make retries rare.
int create_temporary(const std::filesystem::path& target, const std::filesystem::path& shown,
                     std::filesystem::path& temporary) {
  static std::atomic<unsigned long> counter{0};
  for (int attempt = 0;; ++attempt) {
    temporary = target;
    temporary += fmt::format(".tmp.{}.{}", ::getpid(), counter.fetch_add(1));
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    if (errno != EEXIST || attempt == 100)
      throw Error(fmt::format("{}: cannot write file ({})", shown.string(), error_text(errno)));
  }
}

// 0, or the errno of the failed write.
int write_all(int fd, std::string_view text) {
  while (!text.empty()) {
    const auto written = ::write(fd, text.data(), text.size());
    if (written < 0 && errno == EINTR) continue;
    if (written < 0) return errno;
    if (written == 0) return EIO;
    text.remove_prefix(static_cast<std::size_t>(written));
  }
  return 0;
}

}  // namespace

void write_text_file_atomically(const std::filesystem::path& path, std::string_view text) {
  const auto target = resolve_symlinks(path);
  struct stat existing {};
  const bool exists = ::stat(target.c_str(), &existing) == 0;
  if (exists && !S_ISREG(existing.st_mode))
    throw Error(
        fmt::format("{}: not a regular file (ncp only replaces regular files)", path.string()));
  std::filesystem::path temporary;
  const int fd = create_temporary(target, path, temporary);
  // From here on every failure removes the temporary file; the target is left as it was.
  const auto fail = [&](int error, std::string_view what) {
    ::unlink(temporary.c_str());
    throw Error(fmt::format("{}: {} ({})", path.string(), what, error_text(error)));
  };
  int error = write_all(fd, text);
  // A replaced file keeps its permission bits (a new one gets 0666 less the umask).
  if (error == 0 && exists && ::fchmod(fd, existing.st_mode & 07777) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) fail(error, "write failed");
  if (::rename(temporary.c_str(), target.c_str()) != 0) fail(errno, "cannot write file");
}

std::string read_text_file(const std::filesystem::path& path) {
  // O_NONBLOCK: opening a FIFO (or a device) must not wait for a writer; it is refused below.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0)
    throw Error(fmt::format("{}: cannot open file ({})", path.string(), error_text(errno)));
  const struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0)
    throw Error(fmt::format("{}: cannot read file ({})", path.string(), error_text(errno)));
  if (S_ISDIR(st.st_mode)) throw Error(fmt::format("{}: is a directory", path.string()));
  if (!S_ISREG(st.st_mode))
    throw Error(
        fmt::format("{}: not a regular file (a device, FIFO or socket; ncp reads only "
                    "regular files)",
                    path.string()));
  constexpr auto limit = kMaxTextFileBytes;
  const auto too_large = [&] {
    return Error(
        fmt::format("{}: larger than the {} MiB limit for text files", path.string(), limit >> 20));
  };
  if (static_cast<std::uintmax_t>(st.st_size) > limit) throw too_large();
  std::string text;
  text.resize(static_cast<std::size_t>(st.st_size) + 1);  // one more byte: did it grow?
  std::size_t used = 0;
  while (true) {
    if (used == text.size()) {
      if (used > limit) throw too_large();
      text.resize(std::min(limit + 1, 2 * used));
    }
    const auto got = ::read(fd, text.data() + used, text.size() - used);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0)
      throw Error(fmt::format("{}: cannot read file ({})", path.string(), error_text(errno)));
    if (got == 0) break;
    used += static_cast<std::size_t>(got);
  }
  if (used > limit) throw too_large();
  text.resize(used);
  return text;
}

}  // namespace ncp
