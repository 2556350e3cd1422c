// write_text_file_atomically: special files are refused, symlinks keep working, a failed
// write leaves the old file and no temporary behind, concurrent writers never collide.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <set>
#include <string>
#include <thread>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

namespace fs = std::filesystem;
using test::error_of;

std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

TEST(AtomicWrite, RefusesAFifoAndLeavesItInPlace) {
  test::TempDir dir;
  const auto fifo = dir / "pipe.ncp";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto message = error_of([&] { write_text_file_atomically(fifo, "x\n"); });
  EXPECT_THAT(message, HasSubstr(fifo.string() + ": not a regular file"));
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(entries(dir.path()), std::set<std::string>{"pipe.ncp"});
}

TEST(AtomicWrite, RefusesADirectory) {
  test::TempDir dir;
  fs::create_directory(dir / "out.csv");
  const auto message = error_of([&] { write_text_file_atomically(dir / "out.csv", "x\n"); });
  EXPECT_THAT(message, HasSubstr((dir / "out.csv").string() + ": not a regular file"));
  EXPECT_TRUE(fs::is_directory(dir / "out.csv"));
  EXPECT_EQ(entries(dir.path()), std::set<std::string>{"out.csv"});
}

TEST(AtomicWrite, WritesThroughSymlinksAndKeepsThem) {
  test::TempDir dir;
  fs::create_directory(dir / "real");
  test::write_file(dir / "real" / "target.ncp", "old\n");
  fs::create_symlink("real/target.ncp", dir / "link.ncp");  // relative to the link's directory
  fs::create_symlink(dir / "link.ncp", dir / "link2.ncp");  // a chain, absolute
  write_text_file_atomically(dir / "link.ncp", "new\n");
  EXPECT_TRUE(fs::is_symlink(dir / "link.ncp"));
  EXPECT_EQ(read_text_file(dir / "real" / "target.ncp"), "new\n");
  write_text_file_atomically(dir / "link2.ncp", "newer\n");
  EXPECT_TRUE(fs::is_symlink(dir / "link2.ncp"));
  EXPECT_TRUE(fs::is_symlink(dir / "link.ncp"));
  EXPECT_EQ(read_text_file(dir / "real" / "target.ncp"), "newer\n");
  // A dangling link: its target is created, the link stays.
  fs::create_symlink("real/absent.ncp", dir / "dangling.ncp");
  write_text_file_atomically(dir / "dangling.ncp", "created\n");
  EXPECT_TRUE(fs::is_symlink(dir / "dangling.ncp"));
  EXPECT_EQ(read_text_file(dir / "real" / "absent.ncp"), "created\n");
  EXPECT_EQ(entries(dir / "real"), (std::set<std::string>{"absent.ncp", "target.ncp"}));
  EXPECT_EQ(entries(dir.path()),
            (std::set<std::string>{"dangling.ncp", "link.ncp", "link2.ncp", "real"}));
}

TEST(AtomicWrite, RefusesASymlinkLoopAndASymlinkToAFifo) {
  test::TempDir dir;
  fs::create_symlink("b", dir / "a");
  fs::create_symlink("a", dir / "b");
  const auto loop = error_of([&] { write_text_file_atomically(dir / "a", "x\n"); });
  EXPECT_THAT(loop, HasSubstr((dir / "a").string() + ": "));
  EXPECT_THAT(loop, HasSubstr("symbolic links"));
  ASSERT_EQ(::mkfifo((dir / "pipe").c_str(), 0600), 0);
  fs::create_symlink("pipe", dir / "to-pipe");
  const auto fifo = error_of([&] { write_text_file_atomically(dir / "to-pipe", "x\n"); });
  EXPECT_THAT(fifo, HasSubstr("not a regular file"));
  EXPECT_TRUE(fs::is_fifo(dir / "pipe"));
  EXPECT_TRUE(fs::is_symlink(dir / "to-pipe"));
  EXPECT_EQ(entries(dir.path()), (std::set<std::string>{"a", "b", "pipe", "to-pipe"}));
}

// A write that fails half-way (here: the file-size limit, as a full disk would) keeps the old
// content and leaves no temporary file behind.
TEST(AtomicWrite, AFailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
  test::TempDir dir;
  test::write_file(dir / "out.csv", "old\n");
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto previous_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const auto message =
      error_of([&] { write_text_file_atomically(dir / "out.csv", std::string(100000, 'x')); });
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, previous_handler);
  EXPECT_THAT(message, HasSubstr((dir / "out.csv").string() + ": "));
  EXPECT_EQ(read_text_file(dir / "out.csv"), "old\n");
  EXPECT_EQ(entries(dir.path()), std::set<std::string>{"out.csv"});
}

TEST(AtomicWrite, ConcurrentWritersNeverShareATemporaryFile) {
  test::TempDir dir;
  const auto target = dir / "shared.json";
  const std::string a(1 << 16, 'a'), b(1 << 16, 'b');
  write_text_file_atomically(target, a);
  std::atomic<int> failures{0}, torn_reads{0};
  std::atomic<bool> done{false};
  const auto writer = [&](const std::string& text) {
    for (int i = 0; i < 300; ++i) {
      try {
        write_text_file_atomically(target, text);
      } catch (const Error&) {
        ++failures;
      }
    }
  };
  std::thread reader([&] {
    while (!done) {
      const auto text = read_text_file(target);
      if (text != a && text != b) ++torn_reads;
    }
  });
  std::thread first(writer, std::cref(a)), second(writer, std::cref(b));
  first.join();
  second.join();
  done = true;
  reader.join();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(torn_reads, 0);
  EXPECT_EQ(entries(dir.path()), std::set<std::string>{"shared.json"});
}

}  // namespace
}  // namespace ncp
