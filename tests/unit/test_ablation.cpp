// `ncp analyze`'s computations: silencing a neuron holds it at its leak potential (a sensory
// one also loses its input), removing a synapse is the circuit without it, and every variant
// runs the intact circuit's episodes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "ncp/ablation.hpp"
#include "ncp/circuit_io.hpp"
#include "ncp/environment.hpp"
#include "ncp/task.hpp"

namespace ncp {
namespace {

std::vector<std::vector<double>> potentials_of(const Task& task, const Circuit& circuit,
                                               std::uint64_t seed) {
  std::vector<std::vector<double>> p;
  Evaluator(task, circuit).episode(seed, [&](const StepRecord& r) {
    p.emplace_back(r.potentials.begin(), r.potentials.end());
  });
  return p;
}

TEST(Ablation, ASilencedNeuronStaysAtItsLeakPotential) {
  const Task task = load_task("mountaincar-gym");
  const Circuit circuit = load_circuit_for_task(task, "trained");
  const int dva = circuit.find_or_throw("DVA");
  const auto silenced = with_neuron_silenced(task, circuit, dva);
  EXPECT_EQ(silenced.circuit.size(), circuit.size());  // an interneuron needs no stand-in
  const double vleak = circuit.neurons()[static_cast<std::size_t>(dva)].vleak;
  const auto p = potentials_of(silenced.task, silenced.circuit, 3);
  ASSERT_GT(p.size(), 10u);
  for (const auto& step : p) ASSERT_EQ(step[static_cast<std::size_t>(dva)], vleak);
  EXPECT_NE(potentials_of(task, circuit, 3), p);
}

// On the mountain car PLM reads an observation; on the cheetah it reads a projected input
// ((observation @ projection)[0]), which the stand-in must take over just the same.
class SilencedSensoryNeuron : public ::testing::TestWithParam<const char*> {};

TEST_P(SilencedSensoryNeuron, LosesItsInputToAStandIn) {
  const Task task = load_task(GetParam());
  const Circuit circuit = load_circuit_for_task(task, "trained");
  const int plm = circuit.find_or_throw("PLM");
  const auto silenced = with_neuron_silenced(task, circuit, plm);
  ASSERT_EQ(silenced.circuit.size(), circuit.size() + 1);
  EXPECT_EQ(silenced.circuit.projection().input.values, circuit.projection().input.values);
  const auto stand_in = silenced.circuit.find("silenced-PLM");
  ASSERT_TRUE(stand_in.has_value());
  EXPECT_EQ(silenced.circuit.neurons()[static_cast<std::size_t>(*stand_in)].role, Role::sensory);
  // The intact circuit's mapping: what its input makes of PLM for a given observation.
  const Interface intact =
      make_interface(task, circuit, make_environment(task.environment)->sizes());
  const auto& clamped = intact.clamped_neurons();
  const auto plm_clamp = std::find(clamped.begin(), clamped.end(), plm) - clamped.begin();
  std::vector<double> clamp_values(clamped.size());
  const double vleak = circuit.neurons()[static_cast<std::size_t>(plm)].vleak;
  int steps = 0;
  std::set<double> stand_in_values;
  Evaluator(silenced.task, silenced.circuit).episode(4, [&](const StepRecord& r) {
    ++steps;
    ASSERT_EQ(r.potentials[static_cast<std::size_t>(plm)], vleak) << r.step;
    // The stand-in has exactly the potential the input would have given PLM.
    intact.encode(r.observation, clamp_values);
    ASSERT_EQ(r.potentials[static_cast<std::size_t>(*stand_in)],
              clamp_values[static_cast<std::size_t>(plm_clamp)])
        << r.step;
    stand_in_values.insert(r.potentials[static_cast<std::size_t>(*stand_in)]);
  });
  EXPECT_GT(steps, 10);
  EXPECT_GT(stand_in_values.size(), 5u);  // it moved with its input
}

INSTANTIATE_TEST_SUITE_P(Tasks, SilencedSensoryNeuron,
                         ::testing::Values("mountaincar-gym", "halfcheetah"));

// Weight 0 is the synapse taken out: on the reference solver the same episodes, to the bit,
// as a circuit built without it (the float32 engine sums in blocks, so there its last bits
// may differ, and its return is within float32's accuracy: a few 1e-6 of it).
TEST(Ablation, ARemovedSynapseIsTheCircuitWithoutIt) {
  const Task task = load_task("invpend-roboschool");
  const Circuit circuit = load_circuit_for_task(task, "trained");
  for (const int removed : {0, 5, static_cast<int>(circuit.synapses().size()) - 1}) {
    Circuit rebuilt;
    for (const auto& n : circuit.neurons()) rebuilt.add_neuron(n);
    for (int s = 0; s < static_cast<int>(circuit.synapses().size()); ++s)
      if (s != removed) rebuilt.add_synapse(circuit.synapses()[static_cast<std::size_t>(s)]);
    const Evaluator without(task, without_synapse(circuit, removed)), built(task, rebuilt);
    for (const std::uint64_t seed : {9u, 10u}) {
      const auto a = without.reference_episode(seed), b = built.reference_episode(seed);
      EXPECT_EQ(a.training_return, b.training_return) << removed;
      EXPECT_EQ(a.steps, b.steps) << removed;
      EXPECT_NEAR(without.episode(seed).training_return, b.training_return,
                  1e-5 * std::abs(b.training_return))
          << removed;
    }
  }
}

TEST(Ablation, EveryVariantRunsTheIntactCircuitsEpisodes) {
  const Task task = load_task("mountaincar-gym");
  const Circuit circuit = load_circuit_for_task(task, "trained");
  const auto result = ablate(task, circuit, 4, 7);
  ASSERT_EQ(result.neurons.size(), static_cast<std::size_t>(circuit.size()));
  ASSERT_EQ(result.synapses.size(), circuit.synapses().size());
  const auto seeds = episode_seeds(7, 4);
  const auto intact = summarize(training_returns(Evaluator(task, circuit).episodes(seeds)));
  EXPECT_EQ(result.intact.mean, intact.mean);
  const int fwd = circuit.find_or_throw("FWD");
  const auto silenced = with_neuron_silenced(task, circuit, fwd);
  const auto mean =
      summarize(training_returns(Evaluator(silenced.task, silenced.circuit).episodes(seeds))).mean;
  EXPECT_EQ(result.neurons[static_cast<std::size_t>(fwd)].change, mean - intact.mean);
  // Without its forward motor neuron the car cannot climb: the return falls far.
  EXPECT_LT(result.neurons[static_cast<std::size_t>(fwd)].change, -50);
}

// The action never answers a clamped (sensory) neuron, whose potential the next input
// overwrites, and does answer the motor neurons it is read from.
TEST(Ablation, SensitivityIsZeroForClampedNeuronsAndNotForTheMotorNeurons) {
  const Task task = load_task("mountaincar-gym");
  const Circuit circuit = load_circuit_for_task(task, "trained");
  const auto s = action_sensitivity(task, circuit, 2);
  ASSERT_GT(s.steps, 10);
  ASSERT_EQ(s.actions, 1);
  for (const char* sensory : {"PLM", "AVM", "ALM", "PVD"})
    for (int t = 0; t < s.steps; ++t) ASSERT_EQ(s.at(t, 0, circuit.find_or_throw(sensory)), 0.0);
  const auto& m = s.mean_magnitude;
  const double motor = std::max(m[static_cast<std::size_t>(circuit.find_or_throw("FWD"))],
                                m[static_cast<std::size_t>(circuit.find_or_throw("REV"))]);
  EXPECT_GT(motor, 1e-3);
  // Central differences of a smooth map: halving epsilon changes them little.
  const auto finer = action_sensitivity(task, circuit, 2, 0.005);
  for (std::size_t i = 0; i < m.size(); ++i)
    EXPECT_NEAR(finer.mean_magnitude[i], m[i], 1e-3 + 1e-2 * m[i]);
}

}  // namespace
}  // namespace ncp
