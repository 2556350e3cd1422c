// Loading is linear in the size of the file: 100,000-neuron circuits in both formats load,
// and name lookup and the duplicate checks still work at that size. (Timings are measured by
// hand, never asserted: see docs/guarantees.md.)
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <string>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

using test::error_of;
constexpr int kNeurons = 100000;

TEST(LargeCircuit, BnnWithOneHundredThousandNeurons) {
  std::string text = fmt::format("size {}\n", kNeurons);
  for (int i = 0; i + 1 < kNeurons; ++i) text += fmt::format("ex {} {} 1\n", i, i + 1);
  text += "gj 5 7 0.5\n";
  const Circuit c = parse_bnn(text, "big.bnn");
  ASSERT_EQ(c.size(), kNeurons);
  ASSERT_EQ(c.synapses().size(), static_cast<std::size_t>(kNeurons));
  EXPECT_EQ(c.neurons()[0].name, "N0");
  EXPECT_EQ(c.neurons()[0].role, Role::sensory);
  EXPECT_EQ(c.neurons()[500].role, Role::inter);
  EXPECT_EQ(c.neurons()[kNeurons - 1].role, Role::motor);
  EXPECT_EQ(c.find("N99999"), kNeurons - 1);
  EXPECT_EQ(c.find("N100000"), std::nullopt);
  EXPECT_EQ(c.synapses()[kNeurons - 2].source, kNeurons - 2);
  EXPECT_EQ(c.synapses()[kNeurons - 2].target, kNeurons - 1);
  const auto duplicate = error_of([&] { parse_bnn(text + "gj 7 5 1\n", "big.bnn"); });
  EXPECT_THAT(
      duplicate,
      HasSubstr(fmt::format("big.bnn:{}: duplicate gap junction between N7 and N5", kNeurons + 2)));
}

TEST(LargeCircuit, NcpWithOneHundredThousandNeurons) {
  std::string text = "ncp-circuit 1\n";
  for (int i = 0; i < kNeurons; ++i)
    text += fmt::format("neuron n{} {} cm=0.5\n", i, i == 0 ? "sensory" : "inter");
  for (int i = 0; i + 1 < kNeurons; ++i)
    text += fmt::format("{} n{} n{} w=1\n", i % 2 ? "inhibitory" : "excitatory", i, i + 1);
  const Circuit c = parse_ncp(text, "big.ncp");
  ASSERT_EQ(c.size(), kNeurons);
  ASSERT_EQ(c.synapses().size(), static_cast<std::size_t>(kNeurons - 1));
  EXPECT_EQ(c.neurons()[kNeurons - 1].name, "n99999");
  EXPECT_EQ(c.neurons()[kNeurons - 1].cm, 0.5);
  EXPECT_EQ(c.find("n12345"), 12345);
  EXPECT_EQ(c.synapses()[1].kind, SynapseKind::inhibitory);
  EXPECT_EQ(c.synapses()[kNeurons - 2].target, kNeurons - 1);
  EXPECT_EQ(parse_ncp(format_ncp(c), "again.ncp").parameters(), c.parameters());
  const auto name = error_of([&] { parse_ncp(text + "neuron n77777 inter\n", "big.ncp"); });
  EXPECT_THAT(name, HasSubstr("duplicate neuron name 'n77777'"));
  const auto synapse = error_of([&] { parse_ncp(text + "inhibitory n4 n5 w=1\n", "big.ncp"); });
  EXPECT_THAT(synapse, HasSubstr("duplicate synapse between n4 and n5"));
}

TEST(LargeCircuit, RenamingKeepsTheNameIndex) {
  Circuit c = parse_bnn(fmt::format("size {}\n", kNeurons), "big.bnn");
  c.rename_neuron(42, "FORTY_TWO");
  EXPECT_EQ(c.find("FORTY_TWO"), 42);
  EXPECT_EQ(c.find("N42"), std::nullopt);
  Neuron n;
  n.name = "N42";  // free again
  EXPECT_EQ(c.add_neuron(n), kNeurons);
  EXPECT_THAT(error_of([&] { c.rename_neuron(0, "FORTY_TWO"); }),
              HasSubstr("duplicate neuron name"));
  const Circuit copy = c;
  EXPECT_EQ(copy.find("N42"), kNeurons);
}

}  // namespace
}  // namespace ncp
