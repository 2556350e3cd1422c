// Regression tests for what the fuzz harnesses (tests/fuzz) found, one per finding.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <string>

#include "ncp/circuit.hpp"
#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "test_support.hpp"

namespace ncp {
namespace {

using test::error_of;

// fuzz_ncp: a .ncp file with a header and no neurons was accepted, and `ncp circuit convert`
// then wrote "size 0" to a .bnn file that the .bnn reader refuses.
TEST(FuzzFindings, ACircuitWithoutNeuronsIsRefusedAndNeverWrittenAsBnn) {
  EXPECT_EQ(error_of([] { parse_ncp("ncp-circuit 1\nname empty\n", "e.ncp"); }),
            "e.ncp:0: the circuit has no neurons");
  EXPECT_EQ(error_of([] { format_bnn(Circuit{}); }),
            "a .bnn file holds 1 to 100000 neurons; this circuit has 0");
  Circuit large;
  for (int i = 0; i <= kMaxBnnNeurons; ++i) {
    Neuron n;
    n.name = fmt::format("N{}", i);
    large.add_neuron(n);
  }
  EXPECT_EQ(error_of([&] { format_bnn(large); }),
            "a .bnn file holds 1 to 100000 neurons; this circuit has 100001");
}

}  // namespace
}  // namespace ncp
