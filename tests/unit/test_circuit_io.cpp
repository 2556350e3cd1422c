// Circuit files: the ncp format and the original .bnn, round trips and every parser error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

using test::error_of;

TEST(BuiltinCircuit, TwMatchesTheSpec) {
  const Circuit tw = load_circuit("tw");
  ASSERT_EQ(tw.size(), 11);
  EXPECT_EQ(tw.synapses().size(), 28u);
  int gaps = 0;
  for (const auto& s : tw.synapses()) gaps += !s.is_chemical();
  EXPECT_EQ(gaps, 2);
  const char* names[] = {"PVD", "PLM", "AVA", "AVD", "PVC", "AVB",
                         "AVM", "ALM", "DVA", "FWD", "REV"};
  for (int i = 0; i < 11; ++i) EXPECT_EQ(tw.neurons()[i].name, names[i]);
  EXPECT_EQ(tw.neurons_with_role(Role::sensory), (std::vector<int>{0, 1, 6, 7}));
  EXPECT_EQ(tw.neurons_with_role(Role::motor), (std::vector<int>{9, 10}));
  // Same wiring and weights as the original untrained file.
  const Circuit pure = load_circuit(test::reference("tw_pure.bnn").string());
  EXPECT_EQ(format_bnn(tw), format_bnn(pure));
}

TEST(BnnFormat, ReadsEveryReferenceCircuitWithTwNames) {
  for (const char* file : {"tw_pure.bnn", "mountaincar_gym_tw_optimized.bnn",
                           "invpend_roboschool_tw_optimized.bnn", "parking_tw_13neurons.bnn"}) {
    const Circuit c = load_circuit(test::reference(file).string());
    EXPECT_EQ(c.neurons()[2].name, "AVA") << file;
    EXPECT_EQ(c.first_out_of_bounds(), "") << file;
  }
  const Circuit parking = load_circuit(test::reference("parking_tw_13neurons.bnn").string());
  EXPECT_EQ(parking.size(), 13);
  EXPECT_EQ(parking.neurons()[11].name, "LIN");
  EXPECT_EQ(parking.neurons()[11].role, Role::motor);
  const Circuit mc = load_circuit(test::reference("mountaincar_gym_tw_optimized.bnn").string());
  EXPECT_DOUBLE_EQ(mc.neurons()[0].cm, 0.406354);
  EXPECT_DOUBLE_EQ(mc.neurons()[10].vleak, -65.4665);
}

TEST(NcpFormat, RoundTripIsBitIdentical) {
  Circuit c = load_circuit(test::reference("invpend_roboschool_tw_optimized.bnn").string());
  auto params = c.parameters();
  params[0] = 0.1 + 0.2;  // a value with no short decimal form
  params[5] = 1.0 / 3.0;
  c.set_parameters(params);
  c.set_held_potential(8, -12.345678901234567);
  const Circuit back = parse_ncp(format_ncp(c), "roundtrip");
  EXPECT_EQ(back.parameters(), c.parameters());
  EXPECT_EQ(back.neurons()[8].held_potential, c.neurons()[8].held_potential);
  EXPECT_EQ(format_ncp(back), format_ncp(c));
}

TEST(BnnFormat, RoundTripKeepsParameters) {
  const Circuit c = load_circuit(test::reference("mountaincar_gym_tw_optimized.bnn").string());
  const Circuit back = parse_bnn(format_bnn(c), "roundtrip");
  EXPECT_EQ(back.parameters(), c.parameters());
}

TEST(CircuitFiles, SaveAndLoadThroughFiles) {
  test::TempDir dir;
  const Circuit tw = load_circuit("tw");
  save_circuit(tw, dir / "a.ncp");
  save_circuit(tw, dir / "a.bnn");
  EXPECT_EQ(load_circuit((dir / "a.ncp").string()).parameters(), tw.parameters());
  EXPECT_EQ(load_circuit((dir / "a.bnn").string()).parameters(), tw.parameters());
}

TEST(BnnFormat, DefaultsAndNamedConstants) {
  const Circuit c = parse_bnn("# comment\n\nsize 3\ndef W 1.5\nex 0 2 W\ngj 1 2 0.5\n", "x.bnn");
  EXPECT_EQ(c.neurons()[0].cm, 0.05);
  EXPECT_EQ(c.neurons()[0].gleak, 1.0);
  EXPECT_EQ(c.neurons()[0].vleak, -70.0);
  EXPECT_EQ(c.synapses()[0].weight, 1.5);
  EXPECT_EQ(c.synapses()[0].sigma, 0.1);
  EXPECT_EQ(c.neurons()[0].role, Role::sensory);
  EXPECT_EQ(c.neurons()[2].role, Role::motor);
}

struct BadInput {
  const char* text;
  const char* expected;  // must appear in the message
};

TEST(BnnFormat, ErrorsNameFileAndLine) {
  const BadInput cases[] = {
      {"size 3\nfoo 1 2\n", "x.bnn:2: unknown statement 'foo'"},
      {"size 3\nex 0 5 1\n", "x.bnn:2: neuron index '5' must be an integer in 0..2"},
      {"size 3\nex 0 2 1\nex 0 2 2\n", "x.bnn:3: duplicate synapse"},
      {"size 3\ngj 0 2 1\ngj 2 0 2\n", "x.bnn:3: duplicate gap junction"},
      {"size 3\nex 0 2 4\n", "x.bnn:2: weight 4 is outside [0, 3]"},
      {"size 3\ncm 1 0\n", "x.bnn:2: cm 0 is outside [0.001, 1]"},
      {"size 3\nex 0 2 0.5 0.9\n", "x.bnn:2: sigma 0.9 is outside [0.05, 0.5]"},
      {"size 3\nvleak 1 abc\n", "x.bnn:2: 'abc' is not a number"},
      {"size 3\nvleak 1 nan\n", "x.bnn:2: 'nan' is not a number"},
      {"ex 0 1 1\n", "x.bnn:1: 'ex' before the 'size N' statement"},
      {"# nothing\n", "x.bnn:0: missing 'size N' statement"},
      {"size 11\nex 2 0 1\n", "x.bnn:2: synapse AVA -> PVD: PVD is a sensory neuron"},
      {"size 3\nex 0 2\n", "x.bnn:2: 'ex' takes 3 to 4 values, got 2"},
      {"size -2\n", "x.bnn:1: size must be a positive integer"},
  };
  for (const auto& c : cases) {
    const auto message = error_of([&] { parse_bnn(c.text, "x.bnn"); });
    EXPECT_THAT(message, HasSubstr(c.expected)) << "got: " << message;
  }
}

TEST(NcpFormat, ErrorsNameFileAndLine) {
  const std::string head = "ncp-circuit 1\nneuron S sensory\nneuron M motor\n";
  const BadInput cases[] = {
      {"neuron A inter\n", "c.ncp:1: the first statement must be 'ncp-circuit 1'"},
      {"", "c.ncp:0: empty circuit file"},
      {"wire S M\n", "c.ncp:4: unknown statement 'wire'"},
      {"excitatory S X w=1\n", "c.ncp:4: unknown neuron 'X'"},
      {"excitatory S M w=1\ninhibitory S M w=1\n", "c.ncp:5: duplicate synapse between S and M"},
      {"excitatory S M w=3.5\n", "c.ncp:4: w 3.5 is outside [0, 3]"},
      {"excitatory S M w=1x\n", "c.ncp:4: '1x' is not a number"},
      {"excitatory M S w=1\n", "c.ncp:4: synapse M -> S: S is a sensory neuron"},
      {"excitatory S M\n", "c.ncp:4: expected 'excitatory SOURCE TARGET w=V [sigma=V]'"},
      {"excitatory S M sigma=0.2\n", "c.ncp:4: excitatory S M: missing w=V"},
      {"neuron S inter\n", "c.ncp:4: duplicate neuron name 'S'"},
      {"neuron N brain\n", "c.ncp:4: unknown role 'brain'"},
      {"neuron N inter vleak=5\n", "c.ncp:4: vleak 5 is outside [-90, 0]"},
      {"neuron N inter tau=5\n", "c.ncp:4: unknown neuron attribute 'tau'"},
      {"gap_junction S M w=1 sigma=0.1\n", "c.ncp:4: unknown gap_junction attribute 'sigma'"},
  };
  for (const auto& c : cases) {
    const std::string text = std::string(c.text).starts_with("neuron A") || !*c.text
                                 ? std::string(c.text)
                                 : head + c.text;
    const auto message = error_of([&] { parse_ncp(text, "c.ncp"); });
    EXPECT_THAT(message, HasSubstr(c.expected)) << "got: " << message;
  }
}

TEST(CircuitFiles, MissingFileAndUnknownBuiltin) {
  EXPECT_THAT(error_of([] { load_circuit("/nonexistent/c.ncp"); }),
              HasSubstr("no such circuit file"));
  EXPECT_THAT(error_of([] { load_circuit("nope"); }), HasSubstr("built-ins: "));
}

TEST(Circuit, ParameterVectorLayoutAndBounds) {
  const Circuit tw = load_circuit("tw");
  const auto layout = tw.parameter_layout();
  ASSERT_EQ(layout.size(), tw.parameter_count());
  EXPECT_EQ(layout.size(), 26u * 2 + 2 + 11u * 3);
  int weights = 0;
  for (const auto& p : layout) weights += p.kind == ParameterKind::weight;
  EXPECT_EQ(weights, 28);
  Circuit copy = tw;
  auto values = copy.parameters();
  values[0] = 2.5;
  copy.set_parameters(values);
  EXPECT_EQ(copy.synapses()[0].weight, 2.5);
  EXPECT_THROW(copy.set_parameters(std::vector<double>(3)), Error);
}

TEST(Circuit, EditsKeepItValid) {
  Circuit c = load_circuit("tw");
  c.set_neuron_value(2, &Neuron::cm, 0.25);
  c.set_synapse_value(3, &Synapse::sigma, 0.3);
  c.set_held_potential(8, -33.0);
  c.rename_neuron(2, "AVA2");
  EXPECT_EQ(c.neurons()[2].cm, 0.25);
  EXPECT_EQ(c.synapses()[3].sigma, 0.3);
  EXPECT_EQ(c.neurons()[8].held_potential, -33.0);
  EXPECT_EQ(c.find("AVA2"), 2);
  c.rename_neuron(2, "AVA2");  // its own name again
  EXPECT_THAT(error_of([&] { c.rename_neuron(2, "PVD"); }),
              HasSubstr("duplicate neuron name 'PVD'"));
  EXPECT_THAT(error_of([&] { c.rename_neuron(2, ""); }), HasSubstr("needs a name"));
  EXPECT_THAT(error_of([&] { c.set_neuron_value(11, &Neuron::cm, 1); }), HasSubstr("no neuron 11"));
  EXPECT_THAT(error_of([&] { c.set_synapse_value(-1, &Synapse::weight, 1); }),
              HasSubstr("no synapse -1"));
  EXPECT_THAT(error_of([&] { c.set_neuron_value(0, &Neuron::gleak, std::nan("")); }),
              HasSubstr("not a finite number"));
  c.set_held_potential(8, std::nullopt);
  EXPECT_FALSE(c.neurons()[8].held_potential);
}

}  // namespace
}  // namespace ncp
