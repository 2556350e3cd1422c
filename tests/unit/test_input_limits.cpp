// Inputs that would read forever, block forever, run forever or overflow to inf are refused
// with one message naming the file, line or option.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "ncp/circuit_io.hpp"
#include "ncp/engine.hpp"
#include "ncp/error.hpp"
#include "ncp/solver.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

namespace fs = std::filesystem;
using test::error_of;

// Opens the FIFO for writing (and closes it at once) whenever a reader is blocked on it, so a
// reader that wrongly waits gets end-of-file instead of hanging the test.
class FifoUnblocker {
 public:
  explicit FifoUnblocker(fs::path fifo)
      : thread_([this, fifo] {
          while (!stop_) {
            const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
            if (fd >= 0) ::close(fd);
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
          }
        }) {}
  ~FifoUnblocker() {
    stop_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(ReadTextFile, RefusesAFifoInsteadOfBlocking) {
  test::TempDir dir;
  const auto fifo = dir / "c.ncp";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const FifoUnblocker unblocker(fifo);
  const auto message = error_of([&] { load_circuit(fifo.string()); });
  EXPECT_THAT(message, HasSubstr(fifo.string() + ": not a regular file"));
}

TEST(ReadTextFile, RefusesCharacterDevices) {
  for (const char* device : {"/dev/null", "/dev/zero"}) {
    const auto message = error_of([&] { read_text_file(device); });
    EXPECT_THAT(message, HasSubstr(std::string(device) + ": not a regular file"));
  }
}

TEST(ReadTextFile, RefusesFilesOverTheSizeLimit) {
  test::TempDir dir;
  test::write_file(dir / "big.ncp", "");
  fs::resize_file(dir / "big.ncp", (64u << 20) + 1);  // sparse: no disk space used
  const auto message = error_of([&] { load_circuit((dir / "big.ncp").string()); });
  EXPECT_THAT(message, HasSubstr((dir / "big.ncp").string() + ": larger than the 64 MiB limit"));
  fs::resize_file(dir / "big.ncp", 64u << 20);  // exactly at the limit: read
  EXPECT_EQ(read_text_file(dir / "big.ncp").size(), 64u << 20);
}

TEST(TaskLimits, SolverRefusesUnfoldsOverTheMaximum) {
  const Circuit tw = load_circuit("tw");
  SolverOptions options;
  options.unfolds = 10001;
  const auto message = error_of([&] { Solver(tw, {}, options); });
  EXPECT_THAT(message, HasSubstr("solver unfolds must be in 1..10000, got 10001"));
  const auto engine = error_of([&] { CompiledCircuit(tw, {}, options); });
  EXPECT_THAT(engine, HasSubstr("solver unfolds must be in 1..10000, got 10001"));
}

TEST(HeldPotential, BoundedInBothFormats) {
  const auto ncp = error_of(
      [] { parse_ncp("ncp-circuit 1\nneuron S sensory\nneuron H inter hold=1e308\n", "c.ncp"); });
  EXPECT_THAT(ncp, HasSubstr("c.ncp:3: hold 1e+308 is outside [-10000, 10000]"));
  const auto bnn = error_of([] { parse_bnn("size 3\nconst 0 -1e308\n", "x.bnn"); });
  EXPECT_THAT(bnn, HasSubstr("x.bnn:2: const -1e+308 is outside [-10000, 10000]"));
  EXPECT_EQ(parse_bnn("size 3\nconst 0 -10000\n", "x.bnn").neurons()[0].held_potential, -1e4);
  EXPECT_EQ(
      parse_ncp("ncp-circuit 1\nneuron H inter hold=1e4\n", "c.ncp").neurons()[0].held_potential,
      1e4);
}

TEST(HeldPotential, BoundedWhenSetOrAdded) {
  Circuit c = load_circuit("tw");
  EXPECT_THAT(error_of([&] { c.set_held_potential(8, 1e308); }),
              HasSubstr("outside [-10000, 10000]"));
  Neuron n;
  n.name = "H";
  n.held_potential = 2e4;
  EXPECT_THAT(error_of([&] { c.add_neuron(n); }), HasSubstr("outside [-10000, 10000]"));
}

}  // namespace
}  // namespace ncp
