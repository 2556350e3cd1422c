// The compiled Model every back end reads: validation, each neuron's update rule, and the
// synapses filed under the neuron they drive in the circuit's order.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "engine/program.hpp"
#include "ncp/engine.hpp"
#include "ncp/error.hpp"
#include "ncp/model.hpp"
#include "ncp/solver.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

Neuron named(const char* name) {
  Neuron n;
  n.name = name;
  return n;
}

// A (clamped), B (held), C, D; chemical A->C, gap C=D, chemical B->D, chemical D->C.
Circuit four_neurons() {
  Circuit c;
  c.add_neuron(named("A"));
  auto held = named("B");
  held.held_potential = -20.0;
  c.add_neuron(held);
  c.add_neuron(named("C"));
  c.add_neuron(named("D"));
  c.add_synapse({0, 2, SynapseKind::excitatory, 1.0, 0.2});
  c.add_synapse({2, 3, SynapseKind::gap_junction, 0.5, 0.1});
  c.add_synapse({1, 3, SynapseKind::inhibitory, 2.0, 0.3});
  c.add_synapse({3, 2, SynapseKind::excitatory, 0.7, 0.4});
  return c;
}

std::vector<std::pair<int, int>> inputs_of(const Model& m, int neuron) {
  std::vector<std::pair<int, int>> out;
  for (const auto& in : m.inputs(neuron)) out.emplace_back(in.synapse, in.other);
  return out;
}

TEST(Model, DecidesEachNeuronsUpdateOnce) {
  const Model m(four_neurons(), {0});
  EXPECT_EQ(m.update(0), NeuronUpdate::clamped);
  EXPECT_EQ(m.update(1), NeuronUpdate::held);
  EXPECT_EQ(m.update(2), NeuronUpdate::integrated);
  EXPECT_EQ(m.held(), std::vector<int>{1});
  EXPECT_EQ(m.integrated_neurons(), (std::vector<int>{2, 3}));
  // A held neuron that a mapping clamps is clamped (its input wins).
  const Model clamped_held(four_neurons(), {1});
  EXPECT_EQ(clamped_held.update(1), NeuronUpdate::clamped);
  EXPECT_TRUE(clamped_held.held().empty());
  EXPECT_EQ(clamped_held.integrated_neurons(), (std::vector<int>{0, 2, 3}));
}

TEST(Model, FilesSynapsesUnderTheNeuronTheyDriveInCircuitOrder) {
  const Model both(four_neurons(), {0});
  EXPECT_EQ(inputs_of(both, 2), (std::vector<std::pair<int, int>>{{0, 0}, {1, 3}, {3, 3}}));
  EXPECT_EQ(inputs_of(both, 3), (std::vector<std::pair<int, int>>{{1, 2}, {2, 1}}));
  EXPECT_TRUE(inputs_of(both, 0).empty());
  // The original code's one-sided gap junctions drive only their target.
  SolverOptions one_sided;
  one_sided.gap_junctions = GapJunctionMode::one_sided;
  const Model target_only(four_neurons(), {0}, one_sided);
  EXPECT_EQ(inputs_of(target_only, 2), (std::vector<std::pair<int, int>>{{0, 0}, {3, 3}}));
  EXPECT_EQ(inputs_of(target_only, 3), (std::vector<std::pair<int, int>>{{1, 2}, {2, 1}}));
}

TEST(Model, OneValidationForEveryBackEnd) {
  SolverOptions bad_dt;
  bad_dt.dt = 0;
  SolverOptions bad_unfolds;
  bad_unfolds.unfolds = kMaxUnfolds + 1;
  const auto c = four_neurons();
  for (const auto& [clamped, options, expected] :
       {std::tuple{std::vector<int>{4}, SolverOptions{}, "clamped neuron 4 is not in the circuit"},
        std::tuple{std::vector<int>{}, bad_dt, "solver time step must be positive, got 0"},
        std::tuple{std::vector<int>{}, bad_unfolds, "solver unfolds must be in 1..10000"}}) {
    EXPECT_THAT(test::error_of([&] { Model(c, clamped, options); }), HasSubstr(expected));
    EXPECT_THAT(test::error_of([&] { Solver(c, clamped, options); }), HasSubstr(expected));
    EXPECT_THAT(test::error_of([&] { CompiledCircuit(c, clamped, options); }), HasSubstr(expected));
  }
}

// The reference solver and the engine built from one Model give what they give when each is
// built from the circuit (the bit-identity tests of test_engine.cpp compare the two).
TEST(Model, BackEndsBuiltFromOneModelEqualTheirCircuitConstructors) {
  const auto c = four_neurons();
  const Model m(c, {0});
  const Solver from_model(m), from_circuit(c, {0});
  std::vector<double> a(4), b(4), scratch(4);
  from_model.reset(a);
  from_circuit.reset(b);
  EXPECT_EQ(a[1], -20.0);
  for (int step = 0; step < 50; ++step) {
    const double input[] = {-70.0 + step};
    from_model.advance(a, input, scratch);
    from_circuit.advance(b, input, scratch);
  }
  EXPECT_EQ(a, b);
  EXPECT_EQ(engine::compiled_data(CompiledCircuit(m)).integrated,
            engine::compiled_data(CompiledCircuit(c, {0})).integrated);
}

}  // namespace
}  // namespace ncp
