// The wiring generators (docs/wiring.md): ncps' NCP and AutoNCP rules, the original random
// circuits, fully connected circuits; and a generated circuit trains.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <set>
#include <span>
#include <utility>
#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/generate.hpp"
#include "ncp/search.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

using test::error_of;

Role role_of(const Circuit& c, int neuron) {
  return c.neurons()[static_cast<std::size_t>(neuron)].role;
}

// Replays ncps' NCP construction over the synapses in the order they were made: each
// picker's `count` distinct picks, then the fill-ins of every neuron no pick reached.
class NcpReplay {
 public:
  explicit NcpReplay(const Circuit& c) : c_(c) {}

  // `fan_in`: the picked neurons are the sources (command -> motor).
  void layer(Role pickers, Role picked, int count, bool fan_in) {
    const auto from = c_.neurons_with_role(pickers);
    const auto to = c_.neurons_with_role(picked);
    std::set<int> reached;
    for (const int p : from) {
      std::set<int> picks;
      for (int k = 0; k < count; ++k) {
        const auto [mine, other] = next(fan_in);
        EXPECT_EQ(mine, p);
        EXPECT_EQ(role_of(c_, other), picked);
        picks.insert(other);
      }
      EXPECT_EQ(picks.size(), static_cast<std::size_t>(count)) << "picks are distinct";
      reached.insert(picks.begin(), picks.end());
    }
    const auto fill = std::clamp<long long>(
        static_cast<long long>(from.size()) * count / static_cast<long long>(to.size()), 1,
        static_cast<long long>(from.size()));
    for (const int t : to) {
      if (reached.count(t)) continue;
      std::set<int> sources;
      for (long long k = 0; k < fill; ++k) {
        const auto [mine, other] = next(fan_in);
        EXPECT_EQ(other, t);
        EXPECT_EQ(role_of(c_, mine), pickers);
        sources.insert(mine);
      }
      EXPECT_EQ(sources.size(), static_cast<std::size_t>(fill));
    }
  }
  void recurrent(int count) {
    std::set<std::pair<int, int>> pairs;
    for (int k = 0; k < count; ++k) {
      const auto [s, t] = next(false);
      EXPECT_EQ(role_of(c_, s), Role::command);
      EXPECT_EQ(role_of(c_, t), Role::command);
      pairs.insert({s, t});
    }
    EXPECT_EQ(pairs.size(), static_cast<std::size_t>(count));
  }
  bool at_end() const { return at_ == c_.synapses().size(); }

 private:
  // The next synapse as (picker side, picked side).
  std::pair<int, int> next(bool fan_in) {
    if (at_ >= c_.synapses().size()) {
      ADD_FAILURE() << "fewer synapses than the rules make";
      return {-1, -1};
    }
    const auto& s = c_.synapses()[at_++];
    EXPECT_TRUE(s.is_chemical());
    return fan_in ? std::pair(s.target, s.source) : std::pair(s.source, s.target);
  }
  const Circuit& c_;
  std::size_t at_ = 0;
};

void expect_ncp_rules(const Circuit& c, const NcpWiringOptions& o) {
  EXPECT_EQ(c.neurons_with_role(Role::sensory).size(), static_cast<std::size_t>(o.sizes.sensory));
  EXPECT_EQ(c.neurons_with_role(Role::inter).size(), static_cast<std::size_t>(o.sizes.inter));
  EXPECT_EQ(c.neurons_with_role(Role::command).size(), static_cast<std::size_t>(o.sizes.command));
  EXPECT_EQ(c.neurons_with_role(Role::motor).size(), static_cast<std::size_t>(o.sizes.motor));
  NcpReplay replay(c);
  replay.layer(Role::sensory, Role::inter, o.sensory_fanout, false);
  replay.layer(Role::inter, Role::command, o.inter_fanout, false);
  replay.recurrent(o.recurrent_command_synapses);
  replay.layer(Role::motor, Role::command, o.motor_fanin, true);
  EXPECT_TRUE(replay.at_end()) << "more synapses than the rules make";
  // Only forward between consecutive layers, plus command -> command.
  const std::set<std::pair<Role, Role>> allowed{{Role::sensory, Role::inter},
                                                {Role::inter, Role::command},
                                                {Role::command, Role::command},
                                                {Role::command, Role::motor}};
  std::vector<int> inputs(static_cast<std::size_t>(c.size())),
      outputs(static_cast<std::size_t>(c.size()));
  for (const auto& s : c.synapses()) {
    EXPECT_TRUE(allowed.count({role_of(c, s.source), role_of(c, s.target)}))
        << c.neurons()[s.source].name << " -> " << c.neurons()[s.target].name;
    ++inputs[static_cast<std::size_t>(s.target)];
    ++outputs[static_cast<std::size_t>(s.source)];
  }
  // ncps' guarantees: no inter, command or motor neuron without an input, no sensory, inter or
  // command neuron without an output.
  for (int i = 0; i < c.size(); ++i) {
    const Role r = role_of(c, i);
    if (r != Role::sensory) {
      EXPECT_GT(inputs[static_cast<std::size_t>(i)], 0) << c.neurons()[i].name;
    }
    if (r != Role::motor) {
      EXPECT_GT(outputs[static_cast<std::size_t>(i)], 0) << c.neurons()[i].name;
    }
  }
  EXPECT_EQ(c.first_out_of_bounds(), "");
}

AutoNcpOptions auto_ncp(int units, int motor, int sensory = 4, double sparsity = 0.5) {
  AutoNcpOptions o;
  o.units = units;
  o.motor = motor;
  o.sensory = sensory;
  o.sparsity = sparsity;
  return o;
}

NcpWiringOptions sample_ncp() {
  NcpWiringOptions o;
  o.sizes = {6, 8, 5, 3};
  o.sensory_fanout = 3;
  o.inter_fanout = 2;
  o.recurrent_command_synapses = 4;
  o.motor_fanin = 2;
  return o;
}

TEST(GenerateNcp, FollowsNcpsRulesForEverySeed) {
  const auto o = sample_ncp();
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    expect_ncp_rules(generate_ncp_wiring(o, seed), o);
  }
}

TEST(GenerateNcp, FillsInNeuronsNoFanOutReached) {
  // One sensory neuron picking 1 of 6 inter neurons leaves 5 for the fill-in rule.
  NcpWiringOptions o = sample_ncp();
  o.sizes = {1, 6, 6, 1};
  o.sensory_fanout = 1;
  o.inter_fanout = 1;
  o.motor_fanin = 1;
  o.recurrent_command_synapses = 36;  // every command -> command pair
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE(seed);
    const Circuit c = generate_ncp_wiring(o, seed);
    expect_ncp_rules(c, o);
  }
}

TEST(GenerateNcp, GenericNamesAndInitialValues) {
  const Circuit c = generate_ncp_wiring(sample_ncp(), 3);
  EXPECT_EQ(c.neurons()[0].name, "S0");
  EXPECT_EQ(c.neurons()[6].name, "I0");
  EXPECT_EQ(c.neurons()[14].name, "C0");
  EXPECT_EQ(c.neurons()[21].name, "M2");
  bool excitatory = false, inhibitory = false;
  for (const auto& n : c.neurons()) {
    EXPECT_EQ(n.cm, 0.05);
    EXPECT_EQ(n.gleak, 1.0);
    EXPECT_EQ(n.vleak, -70.0);
  }
  for (const auto& s : c.synapses()) {
    EXPECT_GE(s.weight, 0.0);
    EXPECT_LE(s.weight, 2.0);
    EXPECT_EQ(s.sigma, 0.1);
    excitatory |= s.kind == SynapseKind::excitatory;
    inhibitory |= s.kind == SynapseKind::inhibitory;
  }
  EXPECT_TRUE(excitatory && inhibitory);
}

TEST(GenerateNcp, SameSeedSameFileOtherSeedOtherCircuit) {
  const auto o = sample_ncp();
  EXPECT_EQ(format_ncp(generate_ncp_wiring(o, 5)), format_ncp(generate_ncp_wiring(o, 5)));
  EXPECT_NE(format_ncp(generate_ncp_wiring(o, 5)), format_ncp(generate_ncp_wiring(o, 6)));
}

TEST(GenerateNcp, RefusesImpossibleOptions) {
  auto o = sample_ncp();
  o.sensory_fanout = 9;
  EXPECT_THAT(error_of([&] { generate_ncp_wiring(o, 1); }),
              HasSubstr("sensory fan-out 9 is larger than the 8 inter neurons"));
  o = sample_ncp();
  o.motor_fanin = 6;
  EXPECT_THAT(error_of([&] { generate_ncp_wiring(o, 1); }),
              HasSubstr("motor fan-in 6 is larger than the 5 command neurons"));
  o = sample_ncp();
  o.sizes.inter = 0;
  EXPECT_THAT(error_of([&] { generate_ncp_wiring(o, 1); }),
              HasSubstr("the number of inter neurons must be from 1"));
  o = sample_ncp();
  o.recurrent_command_synapses = 26;
  EXPECT_THAT(error_of([&] { generate_ncp_wiring(o, 1); }), HasSubstr("recurrent"));
  o = sample_ncp();
  o.initial.weight = {0.0, 3.5};
  EXPECT_THAT(error_of([&] { generate_ncp_wiring(o, 1); }),
              HasSubstr("initial highest weight 3.5 is outside [0, 3]"));
}

TEST(GenerateAutoNcp, UsesNcpsFormulas) {
  const auto o = auto_ncp_options(auto_ncp(19, 2));
  EXPECT_EQ(o.sizes, (RoleSizes{4, 11, 6, 2}));
  EXPECT_EQ(o.sensory_fanout, 5);  // int(11 * 0.5)
  EXPECT_EQ(o.inter_fanout, 3);
  EXPECT_EQ(o.recurrent_command_synapses, 6);
  EXPECT_EQ(o.motor_fanin, 3);
  const auto sparse = auto_ncp_options(auto_ncp(19, 2, 3, 0.9));
  EXPECT_EQ(sparse.sizes, (RoleSizes{3, 11, 6, 2}));
  EXPECT_EQ(sparse.sensory_fanout, 1);
  EXPECT_EQ(sparse.inter_fanout, 1);
  EXPECT_EQ(sparse.recurrent_command_synapses, 1);
  EXPECT_EQ(sparse.motor_fanin, 1);
  const Circuit c = generate_auto_ncp(auto_ncp(19, 2), 4);
  expect_ncp_rules(c, o);
}

TEST(GenerateAutoNcp, DefaultIsTwSizedWithTwNames) {
  const Circuit c = generate_auto_ncp({}, 1);
  const Circuit tw = load_circuit("tw");
  ASSERT_EQ(c.size(), tw.size());
  for (int i = 0; i < c.size(); ++i) {
    EXPECT_EQ(c.neurons()[i].name, tw.neurons()[i].name);
    EXPECT_EQ(c.neurons()[i].role, tw.neurons()[i].role);
  }
  expect_ncp_rules(c, auto_ncp_options({}));
}

TEST(GenerateAutoNcp, RefusesWhatNcpsRefuses) {
  EXPECT_THAT(error_of([] { generate_auto_ncp(auto_ncp(5, 3), 1); }),
              HasSubstr("motor neurons must be from 1 to units - 3"));
  EXPECT_THAT(error_of([] { generate_auto_ncp(auto_ncp(10, 2, 4, 0.05), 1); }),
              HasSubstr("sparsity must be from 0.1 to 1"));
}

TEST(GenerateRandom, DefaultIsTheOriginalsTwSizedCircuit) {
  const Circuit c = generate_random_circuit({}, 1);
  const Circuit tw = load_circuit("tw");
  ASSERT_EQ(c.size(), 11);
  EXPECT_EQ(c.synapses().size(), 28u);
  for (int i = 0; i < c.size(); ++i) {
    EXPECT_EQ(c.neurons()[i].name, tw.neurons()[i].name);
    EXPECT_EQ(c.neurons()[i].role, tw.neurons()[i].role);
  }
  int kinds[3] = {0, 0, 0};
  for (const auto& s : c.synapses()) {
    EXPECT_NE(role_of(c, s.target), Role::sensory);
    EXPECT_GE(s.weight, 0.0);
    EXPECT_LE(s.weight, 2.0);
    ++kinds[static_cast<int>(s.kind)];
  }
  EXPECT_GT(kinds[0], 0);
  EXPECT_GT(kinds[1], 0);
  EXPECT_GT(kinds[2], 0);
  EXPECT_EQ(c.first_out_of_bounds(), "");
  // Reads back to the same circuit (no duplicate pair, nothing out of bounds).
  EXPECT_EQ(format_ncp(parse_ncp(format_ncp(c), "random")), format_ncp(c));
}

TEST(GenerateRandom, SameSeedSameFileOtherSeedOtherCircuit) {
  EXPECT_EQ(format_ncp(generate_random_circuit({}, 2)), format_ncp(generate_random_circuit({}, 2)));
  EXPECT_NE(format_ncp(generate_random_circuit({}, 2)), format_ncp(generate_random_circuit({}, 3)));
}

TEST(GenerateRandom, FillsEveryChemicalPairWithoutDuplicates) {
  RandomCircuitOptions o;
  o.sizes = {2, 1, 1, 1};
  o.synapses = 15;  // 5 neurons x 3 non-sensory: all that is allowed
  const Circuit c = generate_random_circuit(o, 9);
  EXPECT_EQ(c.synapses().size(), 15u);
  EXPECT_EQ(c.neurons()[0].name, "S0");
  o.synapses = 16;
  EXPECT_THAT(error_of([&] { generate_random_circuit(o, 9); }),
              HasSubstr("the number of synapses (at most neurons x non-sensory neurons) must be "
                        "from 0 to 15, got 16"));
}

TEST(GenerateFull, EveryNonSensoryNeuronHearsEveryOther) {
  FullCircuitOptions o;
  o.sizes = {3, 2, 2, 1};
  const Circuit c = generate_full_circuit(o, 1);
  EXPECT_EQ(c.synapses().size(), 8u * 5 - 5);
  std::set<std::pair<int, int>> pairs;
  for (const auto& s : c.synapses()) {
    EXPECT_NE(s.source, s.target);
    pairs.insert({s.source, s.target});
  }
  for (int t = 0; t < c.size(); ++t)
    for (int s = 0; s < c.size(); ++s)
      if (role_of(c, t) != Role::sensory && s != t) {
        EXPECT_TRUE(pairs.count({s, t})) << s << " -> " << t;
      }
  o.self_connections = true;
  EXPECT_EQ(generate_full_circuit(o, 1).synapses().size(), 8u * 5);
  EXPECT_EQ(format_ncp(generate_full_circuit(o, 1)), format_ncp(generate_full_circuit(o, 1)));
  EXPECT_NE(format_ncp(generate_full_circuit(o, 1)), format_ncp(generate_full_circuit(o, 2)));
}

TEST(GenerateFull, RefusesTooManySynapses) {
  FullCircuitOptions o;
  o.sizes = {1000, 1000, 1000, 1000};
  EXPECT_THAT(error_of([&] { generate_full_circuit(o, 1); }),
              HasSubstr("at most 1000000 are generated"));
}

// Pays the action each step: a task every circuit can learn, whose objective starts on the
// plateau of a silent circuit (motor neurons below the motor range: 0) and rises as soon as the
// search makes the positive motor neuron fire. (Mountain car is a poor judge: a silent circuit
// is its do-nothing optimum, where the paper's method rejects every move.)
class PushRight : public test::MountainCarShaped {
 public:
  PushRight() : MountainCarShaped("push-right") {}
  void reset(std::uint64_t, std::span<double> observation) override { observe(observation); }
  StepResult step(std::span<const double> action, std::span<double> observation) override {
    observe(observation);
    return {action[0], false, false};
  }

 private:
  static void observe(std::span<double> observation) {
    observation[0] = 0.3;
    observation[1] = -0.2;
  }
};

// A generated 19-neuron NCP (AutoNCP: 15 units, plus 4 sensory neurons), its neurons named
// in the task: a short search of Algorithm 1 raises the objective.
TEST(GenerateAutoNcp, AGeneratedCircuitTrains) {
  const Circuit c = generate_auto_ncp(auto_ncp(15, 2), 1);
  ASSERT_EQ(c.size(), 19);
  const Task task = test::small_task(
      {"horizon=20", "sensory[0].positive=S0", "sensory[0].negative=S1", "sensory[1].positive=S2",
       "sensory[1].negative=S3", "motor[0].positive=M0", "motor[0].negative=M1"});
  const EnvironmentFactory push = [] { return std::make_unique<PushRight>(); };
  RandomSearchAgent agent(task, c, push, 7, 0);
  const double before = agent.state().objective;
  for (int i = 0; i < 30; ++i) agent.iterate();
  EXPECT_GT(agent.state().objective, before + 1.0);
}

}  // namespace
TEST(WithParametersDrawn, KeepsTheStructureAndDrawsEveryParameterWithinItsBounds) {
  const Circuit tw = load_circuit("tw");
  const Circuit a = with_parameters_drawn(tw, 1);
  const Circuit b = with_parameters_drawn(tw, 2);
  EXPECT_EQ(a.parameters(), with_parameters_drawn(tw, 1).parameters());  // the seed names it
  const auto layout = tw.parameter_layout();
  ASSERT_EQ(a.parameters().size(), layout.size());
  int moved = 0;
  for (std::size_t i = 0; i < layout.size(); ++i) {
    EXPECT_TRUE(layout[i].bounds.contains(a.parameters()[i])) << i;
    moved += a.parameters()[i] != b.parameters()[i] && a.parameters()[i] != tw.parameters()[i];
  }
  EXPECT_EQ(moved, static_cast<int>(layout.size()));
  EXPECT_EQ(a.neurons().size(), tw.neurons().size());
  ASSERT_EQ(a.synapses().size(), tw.synapses().size());
  for (std::size_t s = 0; s < tw.synapses().size(); ++s) {
    EXPECT_EQ(a.synapses()[s].kind, tw.synapses()[s].kind);
    EXPECT_EQ(a.synapses()[s].source, tw.synapses()[s].source);
    EXPECT_EQ(a.synapses()[s].target, tw.synapses()[s].target);
  }
}

}  // namespace ncp
