// The fast engine against the reference solver (ncp::Solver): potentials, returns, and the
// bit-identity of its kernels across instruction sets, lanes, threads and batch/single runs.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/engine.hpp"
#include "ncp/error.hpp"
#include "ncp/generate.hpp"
#include "ncp/random.hpp"
#include "ncp/rollout.hpp"
#include "ncp/solver.hpp"
#include "ncp/task.hpp"
#include "test_support.hpp"

namespace {

using ncp::Circuit;

// The sensory neurons of the TW circuit (PVD, PLM, AVM, ALM).
const std::vector<int> kTwSensory{0, 1, 6, 7};

const ncp::Precision kPrecisions[] = {ncp::Precision::float32, ncp::Precision::float64};

ncp::SolverOptions with_precision(ncp::Precision precision, ncp::SolverOptions options = {}) {
  options.precision = precision;
  return options;
}

Circuit reference_circuit(const std::string& file) {
  return ncp::load_circuit(ncp::test::reference(file).string());
}

// A random circuit like the original release's control: `neurons` neurons of which the
// first `sensory` are inputs, `synapses` random synapses of random kind and weight U(0, 2)
// into non-sensory neurons, and random neuron parameters within the bounds; sigma U(0.05,
// max_sigma).
Circuit random_circuit(std::uint64_t seed, int neurons, int sensory, int synapses,
                       double max_sigma = 0.5) {
  ncp::Random random(seed);
  Circuit c;
  for (int i = 0; i < neurons; ++i) {
    ncp::Neuron n;
    n.name = fmt::format("n{}", i);
    n.role = i < sensory ? ncp::Role::sensory : ncp::Role::inter;
    n.cm = random.uniform(0.001, 1.0);
    n.gleak = random.uniform(0.05, 5.0);
    n.vleak = random.uniform(-90.0, 0.0);
    c.add_neuron(n);
  }
  std::vector<std::pair<int, int>> used;
  while (static_cast<int>(c.synapses().size()) < synapses) {
    ncp::Synapse s;
    s.source = static_cast<int>(random.below(static_cast<std::uint64_t>(neurons)));
    s.target =
        sensory + static_cast<int>(random.below(static_cast<std::uint64_t>(neurons - sensory)));
    if (s.source == s.target) continue;
    if (std::find(used.begin(), used.end(), std::pair{s.source, s.target}) != used.end()) continue;
    used.emplace_back(s.source, s.target);
    const auto kind = random.below(3);
    s.kind = kind == 0   ? ncp::SynapseKind::excitatory
             : kind == 1 ? ncp::SynapseKind::inhibitory
                         : ncp::SynapseKind::gap_junction;
    s.weight = random.uniform(0.0, 2.0);
    s.sigma = random.uniform(0.05, max_sigma);
    c.add_synapse(s);
  }
  return c;
}

// Deterministic input potentials for step t of lane `lane`: slow waves plus noise, within
// [-70, 0] mV (beyond -20: the non-saturating mapping extrapolates).
std::vector<double> inputs(std::size_t count, int lane, int t) {
  ncp::Random random(ncp::derive_seed(7, {std::uint64_t(lane), std::uint64_t(t)}));
  std::vector<double> v(count);
  for (std::size_t c = 0; c < count; ++c) {
    const double wave = std::sin(0.01 * t * (1.0 + static_cast<double>(c)) + lane);
    v[c] = std::clamp(-45.0 + 25.0 * wave + 5.0 * random.normal(), -70.0, 0.0);
  }
  return v;
}

struct Agreement {
  double max_difference = 0;          // fast lane vs reference, over every step and neuron
  bool batched_equals_single = true;  // bit for bit
};

// Runs `lanes` rollouts of `steps` environment steps on the reference solver, one batch and
// one single-rollout solver per lane (the kernels of `isa`).
Agreement compare(const Circuit& circuit, const std::vector<int>& clamped,
                  ncp::SolverOptions options, ncp::Isa isa, int lanes, int steps,
                  std::vector<std::vector<double>>* final_potentials = nullptr) {
  const ncp::Solver reference(circuit, clamped, options);
  const ncp::CompiledCircuit compiled(circuit, clamped, options);
  ncp::BatchSolver batch(compiled, lanes, isa);
  std::vector<ncp::RealtimeSolver> singles;
  const auto n = static_cast<std::size_t>(circuit.size());
  std::vector<std::vector<double>> ref(lanes, std::vector<double>(n));
  for (int lane = 0; lane < lanes; ++lane) {
    singles.emplace_back(compiled, isa);
    reference.reset(ref[lane]);
    batch.reset(lane);
  }
  std::vector<double> scratch(n), got(n);
  Agreement a;
  for (int t = 0; t < steps; ++t) {
    for (int lane = 0; lane < lanes; ++lane) {
      const auto in = inputs(clamped.size(), lane, t);
      reference.advance(ref[lane], in, scratch);
      batch.set_inputs(lane, in);
      singles[lane].advance(in);
    }
    batch.advance(lanes);
    for (int lane = 0; lane < lanes; ++lane) {
      batch.potentials(lane, got);
      const auto single = singles[lane].potentials();
      for (std::size_t i = 0; i < n; ++i) {
        a.max_difference = std::max(a.max_difference, std::abs(got[i] - ref[lane][i]));
        a.batched_equals_single = a.batched_equals_single && got[i] == single[i];
      }
    }
  }
  if (final_potentials) {
    final_potentials->clear();
    for (int lane = 0; lane < lanes; ++lane) {
      batch.potentials(lane, got);
      final_potentials->push_back(got);
    }
  }
  return a;
}

TEST(Engine, ExpIsAccurate) {
  const double error = ncp::measure_exp_error(ncp::Precision::float64, 200'000);
  RecordProperty("max_relative_error", fmt::format("{:.3e}", error));
  EXPECT_LT(error, 1e-14);  // the table exp: polynomial 4.5e-15, plus table and rounding
  EXPECT_GT(error, 0.0);    // measured, not assumed
  // float32: polynomial 2.3e-9, table entries and four float roundings (2^-24 = 6e-8 each)
  const double error_f32 = ncp::measure_exp_error(ncp::Precision::float32, 200'000);
  RecordProperty("max_relative_error_float32", fmt::format("{:.3e}", error_f32));
  EXPECT_LT(error_f32, 3e-7);
  EXPECT_GT(error_f32, 1e-9);
}

// The accuracy contract (issue #16): within 1e-3 mV of the reference solver after 10,000
// environment steps, for every precision and kernel set.
TEST(Engine, TwCircuitsAgreeWithReferenceSolver) {
  for (const char* file :
       {"tw_pure.bnn", "mountaincar_gym_tw_optimized.bnn", "invpend_roboschool_tw_optimized.bnn"}) {
    const Circuit circuit = reference_circuit(file);
    for (const ncp::Precision precision : kPrecisions) {
      for (const ncp::Isa isa : ncp::supported_isas()) {
        const auto name =
            fmt::format("{}_{}_{}", file, ncp::to_string(precision), ncp::to_string(isa));
        SCOPED_TRACE(name);
        const auto a = compare(circuit, kTwSensory, with_precision(precision), isa, 5, 10'000);
        EXPECT_LE(a.max_difference, 1e-3);
        RecordProperty("max_mv_" + name, fmt::format("{:.3e}", a.max_difference));
        EXPECT_TRUE(a.batched_equals_single);
      }
    }
  }
}

TEST(Engine, RandomCircuitsAgreeWithReferenceSolver) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Circuit circuit = random_circuit(seed, 11, 4, 28);
    ncp::SolverOptions options;
    if (seed % 2 == 0) options.gap_junctions = ncp::GapJunctionMode::one_sided;
    for (const ncp::Precision precision : kPrecisions) {
      for (const ncp::Isa isa : ncp::supported_isas()) {
        const auto name =
            fmt::format("seed{}_{}_{}", seed, ncp::to_string(precision), ncp::to_string(isa));
        SCOPED_TRACE(name);
        const auto a =
            compare(circuit, {0, 1, 2, 3}, with_precision(precision, options), isa, 3, 10'000);
        EXPECT_LE(a.max_difference, 1e-3);
        RecordProperty("max_mv_" + name, fmt::format("{:.3e}", a.max_difference));
        EXPECT_TRUE(a.batched_equals_single);
      }
    }
  }
}

// Slow neurons (C_m/D = 100 against G_leak = 0.05: 0.05% of the way to the fixed point per
// solver step) are where float32 potentials would stall 1.2e-2 mV short of it (measured: the
// update of model.md iterated in float32 for one neuron, V_leak -60 mV); the
// float32 kernels add each step's change to potentials kept in double, and must agree too.
TEST(Engine, SlowNeuronsAgreeInFloat32) {
  for (const std::uint64_t seed : {21, 22}) {
    Circuit circuit = random_circuit(seed, 11, 4, 20);
    for (int i = 4; i < circuit.size(); ++i) {
      circuit.set_neuron_value(i, &ncp::Neuron::cm, i % 2 ? 1.0 : 0.5);
      circuit.set_neuron_value(i, &ncp::Neuron::gleak, 0.05);
    }
    for (const ncp::Isa isa : ncp::supported_isas()) {
      const auto a =
          compare(circuit, {0, 1, 2, 3}, with_precision(ncp::Precision::float32), isa, 2, 10'000);
      EXPECT_LE(a.max_difference, 1e-3) << seed << " " << ncp::to_string(isa);
      RecordProperty(fmt::format("max_mv_seed{}_{}", seed, ncp::to_string(isa)),
                     fmt::format("{:.3e}", a.max_difference));
    }
  }
}

TEST(Engine, LargeCircuitsUseTheOneLaneKernelAndAgree) {
  // 40 neurons: too many for the register kernel.
  const Circuit circuit = random_circuit(99, 40, 6, 160);
  ncp::SolverOptions options;
  options.unfolds = 6;
  options.dt = 0.02;
  EXPECT_FALSE(ncp::RealtimeSolver(ncp::CompiledCircuit(circuit, {0, 1, 2, 3, 4, 5}, options))
                   .uses_register_kernel());
  for (const ncp::Isa isa : ncp::supported_isas()) {
    SCOPED_TRACE(std::string(ncp::to_string(isa)));
    const auto a = compare(circuit, {0, 1, 2, 3, 4, 5}, options, isa, 9, 2'000);
    EXPECT_LE(a.max_difference, 1e-3);
    EXPECT_TRUE(a.batched_equals_single);
  }
}

// A circuit of 4 sensory and `integrated` other neurons in which every non-sensory neuron has
// `varying` chemical synapses from other non-sensory neurons and two from sensory ones.
Circuit circuit_with_varying_synapses(int integrated, int varying, std::uint64_t seed) {
  Circuit c = random_circuit(seed, 4 + integrated, 4, 0);
  ncp::Random random(seed);
  for (int target = 4; target < c.size(); ++target) {
    for (int k = 0; k < varying + 2; ++k) {
      ncp::Synapse s;
      s.source = k < 2 ? k + target % 3 : 4 + (target - 4 + k - 1) % integrated;
      s.target = target;
      s.kind = random.below(2) == 0 ? ncp::SynapseKind::excitatory : ncp::SynapseKind::inhibitory;
      s.weight = random.uniform(0.0, 2.0);
      s.sigma = random.uniform(0.05, 0.5);
      c.add_synapse(s);
    }
  }
  return c;
}

// The single-rollout kernels are compiled for each small count of varying-source synapses
// per neuron, and for circuits of at most 8 integrated neurons apart from larger ones: every
// one of those variants gives the batched kernels' results bit for bit, in both precisions.
TEST(Engine, SingleRolloutKernelsOfEveryShapeEqualTheBatchedOnes) {
  for (const int integrated : {7, 12}) {
    for (int varying = 1; varying <= std::min(8, integrated - 1); ++varying) {
      const Circuit circuit =
          circuit_with_varying_synapses(integrated, varying, static_cast<std::uint64_t>(varying));
      for (const ncp::Precision precision : kPrecisions) {
        for (const ncp::Isa isa : ncp::supported_isas()) {
          SCOPED_TRACE(fmt::format("{} integrated, {} varying, {}, {}", integrated, varying,
                                   ncp::to_string(precision), ncp::to_string(isa)));
          const auto a = compare(circuit, {0, 1, 2, 3}, with_precision(precision), isa, 2, 300);
          EXPECT_LE(a.max_difference, 1e-3);
          EXPECT_TRUE(a.batched_equals_single);
        }
      }
    }
  }
}

// 24 neurons of which 10 are sensory leave 14 integrated: the float32 register kernel (at most 32
// neurons, 16 integrated) holds them, the float64 one not.
TEST(Engine, MidSizeCircuitsUseTheFloat32RegisterKernelAndAgree) {
  const Circuit circuit = random_circuit(41, 24, 10, 90);
  std::vector<int> sensory(10);
  for (int i = 0; i < 10; ++i) sensory[static_cast<std::size_t>(i)] = i;
  const auto f32 = with_precision(ncp::Precision::float32);
  if (ncp::best_isa() == ncp::Isa::avx512) {
    EXPECT_TRUE(
        ncp::RealtimeSolver(ncp::CompiledCircuit(circuit, sensory, f32)).uses_register_kernel());
    EXPECT_FALSE(ncp::RealtimeSolver(ncp::CompiledCircuit(circuit, sensory,
                                                          with_precision(ncp::Precision::float64)))
                     .uses_register_kernel());
  }
  for (const ncp::Isa isa : ncp::supported_isas()) {
    const auto a = compare(circuit, sensory, f32, isa, 3, 2'000);
    EXPECT_LE(a.max_difference, 1e-3) << ncp::to_string(isa);
    EXPECT_TRUE(a.batched_equals_single) << ncp::to_string(isa);
  }
}

TEST(Engine, HeldNeuronsStayHeld) {
  Circuit circuit = reference_circuit("tw_pure.bnn");
  circuit.set_held_potential(8, -33.0);  // DVA
  for (const ncp::Isa isa : ncp::supported_isas()) {
    std::vector<std::vector<double>> final;
    const auto a = compare(circuit, kTwSensory, {}, isa, 2, 500, &final);
    EXPECT_LE(a.max_difference, 1e-3);
    EXPECT_EQ(final[0][8], -33.0);
  }
}

TEST(Engine, ResultsAreBitIdenticalAcrossInstructionSets) {
  const Circuit circuit = reference_circuit("mountaincar_gym_tw_optimized.bnn");
  for (const ncp::Precision precision : kPrecisions) {
    std::vector<std::vector<double>> first;
    // 37 lanes: 2 whole AVX-512 float32 blocks and a partial one, 4 float64 blocks and more.
    compare(circuit, kTwSensory, with_precision(precision), ncp::Isa::scalar, 37, 1'000, &first);
    for (const ncp::Isa isa : ncp::supported_isas()) {
      std::vector<std::vector<double>> got;
      compare(circuit, kTwSensory, with_precision(precision), isa, 37, 1'000, &got);
      EXPECT_EQ(got, first) << ncp::to_string(isa);  // exact equality, every lane and neuron
    }
  }
}

// Steep sigmoids (sigma up to 40 per mV) put the exp's argument far beyond the clamp at
// +-60 on both sides; every kernel set must clamp alike.
TEST(Engine, SteepSynapsesGiveBitIdenticalResultsAcrossInstructionSets) {
  for (const std::uint64_t seed : {3, 4}) {
    const Circuit circuit = random_circuit(seed, 11, 4, 28, 40.0);
    for (const ncp::Precision precision : kPrecisions) {
      const auto options = with_precision(precision);
      std::vector<std::vector<double>> first;
      const auto a = compare(circuit, {0, 1, 2, 3}, options, ncp::Isa::scalar, 9, 300, &first);
      EXPECT_LE(a.max_difference, 1e-3);
      for (const ncp::Isa isa : ncp::supported_isas()) {
        std::vector<std::vector<double>> got;
        compare(circuit, {0, 1, 2, 3}, options, isa, 9, 300, &got);
        EXPECT_EQ(got, first) << ncp::to_string(isa) << " " << ncp::to_string(precision);
      }
    }
  }
}

// A NaN input (a broken environment) must not give different numbers on different machines.
TEST(Engine, NanInputsGiveTheSameResultsOnEveryInstructionSet) {
  const Circuit circuit = reference_circuit("mountaincar_gym_tw_optimized.bnn");
  for (const ncp::Precision precision : kPrecisions) {
    const ncp::CompiledCircuit compiled(circuit, kTwSensory, with_precision(precision));
    const std::vector<double> in = {-40.0, std::nan(""), -60.0, -20.0};
    std::vector<std::string> first;
    for (const ncp::Isa isa : ncp::supported_isas()) {
      ncp::BatchSolver batch(compiled, 1, isa);
      batch.reset(0);
      for (int t = 0; t < 5; ++t) {
        batch.set_inputs(0, in);
        batch.advance(1);
      }
      std::vector<std::string> got;  // as text: NaN != NaN
      for (int i = 0; i < circuit.size(); ++i)
        got.push_back(fmt::format("{}", batch.potential(0, i)));
      if (first.empty()) first = got;
      EXPECT_EQ(got, first) << ncp::to_string(isa);
    }
  }
}

TEST(Engine, PartialBatchesAndMovedLanes) {
  const Circuit circuit = reference_circuit("mountaincar_gym_tw_optimized.bnn");
  for (const ncp::Precision precision : kPrecisions) {
    const ncp::CompiledCircuit compiled(circuit, kTwSensory, with_precision(precision));
    for (const ncp::Isa isa : ncp::supported_isas()) {
      ncp::BatchSolver batch(compiled, 21, isa);
      ncp::RealtimeSolver single(compiled, isa);
      for (int lane = 0; lane < 21; ++lane) batch.reset(lane);
      // Lane 20 runs 50 steps, then moves to lane 0 and continues as the only active lane.
      for (int t = 0; t < 50; ++t) {
        const auto in = inputs(4, 0, t);
        batch.set_inputs(20, in);
        single.advance(in);
        batch.advance(21);
      }
      batch.move_lane(20, 0);
      for (int t = 50; t < 100; ++t) {
        const auto in = inputs(4, 0, t);
        batch.set_inputs(0, in);
        single.advance(in);
        batch.advance(1);
      }
      for (int i = 0; i < circuit.size(); ++i)
        EXPECT_EQ(batch.potential(0, i), single.potentials()[i]) << ncp::to_string(isa);
    }
  }
}

// `circuit` with every parameter drawn anew within its bounds (seed `seed`), and with
// `zero_inhibitory` the first inhibitory synapse's weight exactly 0 (its own batch runs it on
// the excitatory path, we = 0; a per-lane batch decides by kind).
Circuit redrawn(const Circuit& circuit, std::uint64_t seed, bool zero_inhibitory = false) {
  Circuit c = ncp::with_parameters_drawn(circuit, seed);
  if (!zero_inhibitory) return c;
  const auto layout = c.parameter_layout();
  auto theta = c.parameters();
  for (std::size_t i = 0; i < layout.size(); ++i) {
    const auto& p = layout[i];
    if (p.kind == ncp::ParameterKind::weight &&
        c.synapses()[static_cast<std::size_t>(p.synapse)].kind == ncp::SynapseKind::inhibitory) {
      theta[i] = 0;
      break;
    }
  }
  c.set_parameters(theta);
  return c;
}

TEST(Engine, LanesOfDifferentCircuitsGiveEachCircuitsOwnResults) {
  const Circuit base = reference_circuit("tw_pure.bnn");
  std::vector<ncp::CompiledCircuit> variants;
  for (std::uint64_t v = 0; v < 5; ++v)
    variants.emplace_back(redrawn(base, 100 + v, v == 2), kTwSensory);
  constexpr int kLanes = 37;  // three 16-lane blocks, the last partial
  for (const ncp::Isa isa : ncp::supported_isas()) {
    SCOPED_TRACE(std::string(ncp::to_string(isa)));
    ncp::BatchSolver batch(variants[0], kLanes, isa, ncp::LaneCircuits::per_lane);
    std::vector<ncp::RealtimeSolver> alone;
    std::vector<ncp::BatchSolver> shared;  // each lane's circuit in a batch of its own
    for (int lane = 0; lane < kLanes; ++lane) {
      const auto& circuit = variants[static_cast<std::size_t>(lane) % variants.size()];
      batch.set_circuit(lane, circuit);
      batch.reset(lane);
      alone.emplace_back(circuit, isa);
      shared.emplace_back(circuit, 1, isa);
    }
    const auto step = [&](int active, int t, const std::vector<int>& rollout_of_lane) {
      for (int lane = 0; lane < active; ++lane) {
        const auto in = inputs(4, rollout_of_lane[lane], t);
        batch.set_inputs(lane, in);
        alone[rollout_of_lane[lane]].advance(in);
        shared[rollout_of_lane[lane]].set_inputs(0, in);
        shared[rollout_of_lane[lane]].advance(1);
      }
      batch.advance(active);
    };
    std::vector<int> rollout_of_lane(kLanes);
    for (int lane = 0; lane < kLanes; ++lane) rollout_of_lane[lane] = lane;
    for (int t = 0; t < 150; ++t) step(kLanes, t, rollout_of_lane);
    // The last lane, of another circuit than lane 3's, takes lane 3's place; 4 lanes go on.
    batch.move_lane(kLanes - 1, 3);
    rollout_of_lane[3] = kLanes - 1;
    for (int t = 150; t < 300; ++t) step(4, t, rollout_of_lane);
    for (int lane = 0; lane < 4; ++lane) {
      const int r = rollout_of_lane[lane];
      for (int i = 0; i < base.size(); ++i) {
        ASSERT_EQ(batch.potential(lane, i), alone[r].potentials()[i]) << "lane " << lane;
        ASSERT_EQ(batch.potential(lane, i), shared[r].potential(0, i)) << "lane " << lane;
      }
    }
  }
}

TEST(Engine, LanesOfDifferentCircuitsMustShareTheStructure) {
  const Circuit base = reference_circuit("tw_pure.bnn");
  const ncp::CompiledCircuit compiled(base, kTwSensory);
  ncp::BatchSolver batch(compiled, 16, ncp::best_isa(), ncp::LaneCircuits::per_lane);
  const ncp::CompiledCircuit other(random_circuit(5, 11, 4, 28), kTwSensory);
  EXPECT_NE(ncp::test::error_of([&] {
              batch.set_circuit(0, other);
            }).find("cannot run in one of its lanes"),
            std::string::npos);
  const ncp::CompiledCircuit fewer_inputs(base, {0, 1, 6});
  EXPECT_NE(
      ncp::test::error_of([&] { batch.set_circuit(0, fewer_inputs); }).find("clamped neurons"),
      std::string::npos);
  ncp::BatchSolver one_circuit(compiled, 16);
  EXPECT_NE(ncp::test::error_of([&] { one_circuit.set_circuit(0, compiled); }).find("share"),
            std::string::npos);
  const ncp::CompiledCircuit doubles(base, kTwSensory, with_precision(ncp::Precision::float64));
  EXPECT_NE(ncp::test::error_of([&] {
              ncp::BatchSolver(doubles, 16, ncp::best_isa(), ncp::LaneCircuits::per_lane);
            }).find("float32"),
            std::string::npos);
}

TEST(Engine, RejectsBadInput) {
  const Circuit circuit = reference_circuit("tw_pure.bnn");
  EXPECT_THROW(ncp::CompiledCircuit(circuit, {0, 11}), ncp::Error);
  ncp::SolverOptions bad;
  bad.unfolds = 0;
  EXPECT_THROW(ncp::CompiledCircuit(circuit, kTwSensory, bad), ncp::Error);
  const ncp::CompiledCircuit compiled(circuit, kTwSensory);
  EXPECT_THROW(ncp::BatchSolver(compiled, 0), ncp::Error);
  ncp::BatchSolver batch(compiled, 4);
  EXPECT_THROW(batch.set_inputs(0, std::vector<double>(3)), ncp::Error);
  ncp::RealtimeSolver single(compiled);
  EXPECT_THROW(single.advance(std::vector<double>(5)), ncp::Error);
  EXPECT_THROW(ncp::parse_isa("sse9"), ncp::Error);
  EXPECT_EQ(ncp::parse_isa("avx2"), ncp::Isa::avx2);
  EXPECT_THROW(ncp::parse_precision("float16"), ncp::Error);
  EXPECT_EQ(ncp::parse_precision("float64"), ncp::Precision::float64);
}

// ---------------------------------------------------------------------------------------
// Episodes

class MountainCarEpisodes : public ::testing::Test {
 protected:
  ncp::Task task = ncp::load_task("mountaincar-gym");
  Circuit circuit = reference_circuit("mountaincar_gym_tw_optimized.bnn");
  std::vector<std::uint64_t> seeds = ncp::episode_seeds(3, 40);
};

TEST_F(MountainCarEpisodes, ReturnsAgreeWithReferenceSolver) {
  const ncp::Evaluator evaluator(task, circuit);
  const auto fast = evaluator.episodes(seeds);
  double worst = 0;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const auto ref = evaluator.reference_episode(seeds[i]);
    EXPECT_NEAR(fast[i].training_return, ref.training_return, 1e-3) << i;
    EXPECT_EQ(fast[i].steps, ref.steps) << i;
    EXPECT_EQ(fast[i].terminated, ref.terminated) << i;
    worst = std::max(worst, std::abs(fast[i].training_return - ref.training_return));
  }
  RecordProperty("max_return_difference", fmt::format("{:.3e}", worst));
}

TEST_F(MountainCarEpisodes, SingleEpisodesEqualBatchedOnesExactly) {
  const ncp::Evaluator evaluator(task, circuit);
  const auto batched = evaluator.episodes(seeds);
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const auto single = evaluator.episode(seeds[i]);
    EXPECT_EQ(single.training_return, batched[i].training_return) << i;
    EXPECT_EQ(single.steps, batched[i].steps) << i;
  }
}

TEST_F(MountainCarEpisodes, SameResultsWhateverTheThreadsAndInstructionSet) {
  const ncp::Evaluator evaluator(task, circuit);
  std::vector<ncp::EpisodeResult> first;
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    first = evaluator.episodes(seeds, ncp::Isa::scalar);
  }
  for (const ncp::Isa isa : ncp::supported_isas()) {
    for (int threads : {1, 2, 3}) {
      const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      const auto got = evaluator.episodes(seeds, isa);
      ASSERT_EQ(got.size(), first.size());
      for (std::size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].training_return, first[i].training_return)
            << ncp::to_string(isa) << " threads " << threads << " episode " << i;
        EXPECT_EQ(got[i].steps, first[i].steps);
      }
    }
  }
}

TEST_F(MountainCarEpisodes, OddCountsAndTheUntrainedCircuit) {
  // An untrained circuit rarely reaches the goal: long episodes, lanes finish together.
  const ncp::Evaluator evaluator(task, reference_circuit("tw_pure.bnn"));
  for (int count : {1, 3, 9, 21}) {
    const auto some = ncp::episode_seeds(11, count);
    const auto batched = evaluator.episodes(some);
    ASSERT_EQ(static_cast<int>(batched.size()), count);
    for (int i = 0; i < count; ++i) {
      const auto ref = evaluator.reference_episode(some[i]);
      EXPECT_NEAR(batched[i].training_return, ref.training_return, 1e-3);
      EXPECT_EQ(batched[i].steps, ref.steps);
    }
  }
}

}  // namespace
