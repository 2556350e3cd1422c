// Numbers that become integers (a .bnn neuron index, a trace's step) are range-checked before
// the conversion: a huge, negative or fractional value is an error naming FILE:LINE.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/report.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

using test::error_of;

TEST(BnnFormat, NeuronIndicesMustBeIntegersInRange) {
  const struct {
    const char* text;
    const char* expected;
  } cases[] = {
      {"size 3\ncm 1e10 0.1\n", "x.bnn:2: neuron index '1e10' must be an integer in 0..2"},
      {"size 3\ncm -1e300 0.1\n", "x.bnn:2: neuron index '-1e300' must be an integer in 0..2"},
      {"size 3\ncm 2147483648 0.1\n", "x.bnn:2: neuron index '2147483648' must be an integer"},
      {"size 3\nex 0 1.5 1\n", "x.bnn:2: neuron index '1.5' must be an integer in 0..2"},
      {"size 3\ndef BIG 1e10\ngj BIG 1 1\n", "x.bnn:3: neuron index 'BIG' must be an integer"},
      {"size 3\nex 0 3 1\n", "x.bnn:2: neuron index '3' must be an integer in 0..2"},
      {"size 1e10\n", "x.bnn:1: size must be a positive integer"},
      {"size 2.5\n", "x.bnn:1: size must be a positive integer"},
  };
  for (const auto& c : cases) {
    const auto message = error_of([&] { parse_bnn(c.text, "x.bnn"); });
    EXPECT_THAT(message, HasSubstr(c.expected)) << c.text << "got: " << message;
  }
  EXPECT_EQ(parse_bnn("size 3\ncm 2 0.5\n", "x.bnn").neurons()[2].cm, 0.5);
}

const char* const kTraceHeader = "step,obs0,action0,reward,training_reward,A\n";

TEST(TraceFile, StepsMustBeNonNegativeIntegers) {
  test::TempDir dir;
  for (const char* step : {"1e10", "-1", "1.5", "2147483648", "-1e300"}) {
    test::write_file(dir / "t.csv", std::string(kTraceHeader) + "0,0.1,0.2,1,1,-70\n" + step +
                                        ",0.1,0.2,1,1,-70\n");
    const auto message = error_of([&] { report::read_trace(dir / "t.csv"); });
    EXPECT_THAT(message, HasSubstr((dir / "t.csv").string() + ":3: step '" + step +
                                   "' must be an integer in 0.."));
  }
  test::write_file(dir / "ok.csv",
                   std::string(kTraceHeader) + "0,0.1,0.2,1,1,-70\n7,0,0,0,0,-60\n");
  const auto trace = report::read_trace(dir / "ok.csv");
  EXPECT_EQ(trace.steps, (std::vector<int>{0, 7}));
}

}  // namespace
}  // namespace ncp
