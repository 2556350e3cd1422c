// The solver against values computed by hand from supplementary Eq. 2 (dt 0.01 s).
#include <gtest/gtest.h>

#include <cmath>

#include "ncp/error.hpp"
#include "ncp/solver.hpp"

namespace ncp {
namespace {

Neuron neuron(const char* name, double vleak = -70, double cm = 0.05, double gleak = 1) {
  Neuron n;
  n.name = name;
  n.cm = cm;
  n.gleak = gleak;
  n.vleak = vleak;
  return n;
}

SolverOptions one_step() {
  SolverOptions o;
  o.unfolds = 1;
  return o;
}

TEST(Solver, LeakyNeuronRelaxesTowardsLeakPotential) {
  Circuit c;
  c.add_neuron(neuron("A", -50));
  Solver solver(c, {}, one_step());
  std::vector<double> v(1), scratch(1);
  solver.reset(v);
  EXPECT_EQ(v[0], -70.0);
  // v1 = (5 * -70 - 50) / 6; v2 = (5 * v1 - 50) / 6; v3 likewise.
  const double expected[] = {-400.0 / 6, -1150.0 / 18, -6650.0 / 108};
  for (double e : expected) {
    solver.step(v, scratch);
    EXPECT_NEAR(v[0], e, 1e-12);
  }
}

struct SynapsePair {
  Circuit circuit;
  SynapsePair(SynapseKind kind, double weight) {
    circuit.add_neuron(neuron("PRE"));
    circuit.add_neuron(neuron("POST"));
    Synapse s;
    s.source = 0;
    s.target = 1;
    s.kind = kind;
    s.weight = weight;
    s.sigma = 0.1;
    circuit.add_synapse(s);
  }
};

TEST(Solver, ExcitatorySynapseAtHalfActivation) {
  // Presynaptic neuron clamped at mu = -40 mV: activation 1/2, g = w/2 = 0.5.
  SynapsePair pair(SynapseKind::excitatory, 1.0);
  Solver solver(pair.circuit, {0}, one_step());
  std::vector<double> v(2), scratch(2);
  solver.reset(v);
  const double clamp[] = {-40.0};
  solver.advance(v, clamp, scratch);
  EXPECT_DOUBLE_EQ(v[0], -40.0);
  EXPECT_NEAR(v[1], (5 * -70.0 - 70.0 + 0.5 * 0.0) / 6.5, 1e-12);  // -64.615...
}

TEST(Solver, InhibitorySynapsePullsTowardsMinus90) {
  SynapsePair pair(SynapseKind::inhibitory, 1.0);
  Solver solver(pair.circuit, {0}, one_step());
  std::vector<double> v(2), scratch(2);
  solver.reset(v);
  const double clamp[] = {-40.0};
  solver.advance(v, clamp, scratch);
  EXPECT_NEAR(v[1], (5 * -70.0 - 70.0 + 0.5 * -90.0) / 6.5, 1e-12);  // -71.538...
}

TEST(Solver, SigmoidRisesWithPresynapticPotential) {
  // At -70 mV with sigma 0.1 the activation is 1 / (1 + e^3).
  SynapsePair pair(SynapseKind::excitatory, 2.0);
  Solver solver(pair.circuit, {0}, one_step());
  std::vector<double> v(2), scratch(2);
  solver.reset(v);
  const double clamp[] = {-70.0};
  solver.advance(v, clamp, scratch);
  const double g = 2.0 / (1.0 + std::exp(3.0));
  EXPECT_NEAR(v[1], (5 * -70.0 - 70.0) / (6.0 + g), 1e-12);
}

// A (V_leak 0) and B (V_leak -70) joined by a gap junction A -> B of conductance 1.
std::vector<std::vector<double>> gap_run(GapJunctionMode mode) {
  Circuit c;
  c.add_neuron(neuron("A", 0.0));
  c.add_neuron(neuron("B", -70.0));
  Synapse s;
  s.source = 0;
  s.target = 1;
  s.kind = SynapseKind::gap_junction;
  s.weight = 1.0;
  c.add_synapse(s);
  SolverOptions o = one_step();
  o.gap_junctions = mode;
  Solver solver(c, {}, o);
  std::vector<double> v(2), scratch(2);
  solver.reset(v);
  std::vector<std::vector<double>> out;
  for (int i = 0; i < 2; ++i) {
    solver.step(v, scratch);
    out.push_back(v);
  }
  return out;
}

TEST(Solver, GapJunctionBidirectional) {
  const auto v = gap_run(GapJunctionMode::bidirectional);
  EXPECT_NEAR(v[0][0], (5 * -70.0 + 0 - 70.0) / 7, 1e-12);   // -60
  EXPECT_NEAR(v[0][1], (5 * -70.0 - 70 - 70.0) / 7, 1e-12);  // -70
  EXPECT_NEAR(v[1][0], (5 * -60.0 + 0 - 70.0) / 7, 1e-12);   // -52.857
  EXPECT_NEAR(v[1][1], (5 * -70.0 - 70 - 60.0) / 7, 1e-12);  // -68.571
}

TEST(Solver, GapJunctionOneSidedAsTheOriginalCode) {
  const auto v = gap_run(GapJunctionMode::one_sided);
  EXPECT_NEAR(v[0][0], (5 * -70.0 + 0) / 6, 1e-12);               // -58.333: A feels nothing
  EXPECT_NEAR(v[0][1], (5 * -70.0 - 70 - 70.0) / 7, 1e-12);       // -70
  EXPECT_NEAR(v[1][0], (5 * (-350.0 / 6)) / 6, 1e-12);            // -48.611
  EXPECT_NEAR(v[1][1], (5 * -70.0 - 70 - 350.0 / 6) / 7, 1e-12);  // -68.333
}

TEST(Solver, UnfoldsClampBeforeEveryStep) {
  SynapsePair pair(SynapseKind::excitatory, 1.0);
  SolverOptions ten;  // 10 unfolds of 0.01 s
  Solver unfolded(pair.circuit, {0}, ten);
  Solver single(pair.circuit, {0}, one_step());
  std::vector<double> a(2), b(2), scratch(2);
  unfolded.reset(a);
  single.reset(b);
  const double clamp[] = {-40.0};
  unfolded.advance(a, clamp, scratch);
  for (int i = 0; i < 10; ++i) single.advance(b, clamp, scratch);
  EXPECT_EQ(a, b);
}

TEST(Solver, StaysWithinReversalRangeForStiffParameters) {
  // Tiny C_m against large conductances: the implicit update must not overshoot.
  Circuit c;
  c.add_neuron(neuron("S"));
  c.add_neuron(neuron("M", -90, 0.001, 5));
  Synapse s;
  s.source = 0;
  s.target = 1;
  s.weight = 3;
  s.sigma = 0.5;
  c.add_synapse(s);
  Solver solver(c, {0}, {});
  std::vector<double> v(2), scratch(2);
  solver.reset(v);
  for (double input : {-20.0, 30.0, -90.0, 0.0}) {
    solver.advance(v, std::vector<double>{input}, scratch);
    EXPECT_GE(v[1], -90.0);
    EXPECT_LE(v[1], 0.0);
  }
}

TEST(Solver, RejectsBadOptions) {
  Circuit c;
  c.add_neuron(neuron("A"));
  SolverOptions o;
  o.dt = 0;
  EXPECT_THROW(Solver(c, {}, o), Error);
  o = {};
  o.unfolds = 0;
  EXPECT_THROW(Solver(c, {}, o), Error);
  EXPECT_THROW(Solver(c, {3}, {}), Error);
}

}  // namespace
}  // namespace ncp
