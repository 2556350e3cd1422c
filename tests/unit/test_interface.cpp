// Sensory and motor mappings (paper Eq. 2-5) at, inside and past their bounds.
#include <gtest/gtest.h>

#include <cmath>

#include "ncp/error.hpp"
#include "ncp/interface.hpp"

namespace ncp {
namespace {

SensoryChannel pair_channel() {
  SensoryChannel c;
  c.positive = 0;
  c.negative = 1;
  c.lower = -2.0;
  c.upper = 0.5;
  return c;
}

TEST(SensoryMapping, SignedPairInsideAndAtBounds) {
  const auto c = pair_channel();
  using P = std::pair<double, double>;
  EXPECT_EQ(Interface::sensory_potentials(c, 0.0, false), P(-70, -70));
  EXPECT_EQ(Interface::sensory_potentials(c, 0.25, false), P(-45, -70));
  EXPECT_EQ(Interface::sensory_potentials(c, 0.5, false), P(-20, -70));
  EXPECT_EQ(Interface::sensory_potentials(c, -1.0, false), P(-70, -45));
  EXPECT_EQ(Interface::sensory_potentials(c, -2.0, false), P(-70, -20));
}

TEST(SensoryMapping, PastBoundsExtrapolatesUnlessSaturating) {
  const auto c = pair_channel();
  using P = std::pair<double, double>;
  EXPECT_EQ(Interface::sensory_potentials(c, 1.0, false), P(30, -70));  // the original code
  EXPECT_EQ(Interface::sensory_potentials(c, 1.0, true), P(-20, -70));  // the paper
  EXPECT_EQ(Interface::sensory_potentials(c, -6.0, false), P(-70, 80));
  EXPECT_EQ(Interface::sensory_potentials(c, -6.0, true), P(-70, -20));
  EXPECT_EQ(Interface::sensory_potentials(c, 0.25, true), P(-45, -70));  // inside: the same
}

TEST(SensoryMapping, OneSidedAndArcsin) {
  SensoryChannel c;
  c.positive = 0;
  c.upper = 1.0;
  EXPECT_EQ(Interface::sensory_potentials(c, 0.5, false).first, -45);
  EXPECT_EQ(Interface::sensory_potentials(c, 3.0, false).first, 80);
  EXPECT_EQ(Interface::sensory_potentials(c, 3.0, true).first, -20);
  c.transform = InputTransform::arcsin;
  c.upper = 0.12;
  EXPECT_NEAR(Interface::sensory_potentials(c, std::sin(0.06), false).first, -45, 1e-12);
}

TEST(MotorMapping, PairUsesVloMinus60ByDefault) {
  MotorChannel m{0, 0, 1, -0.3, 0.3};
  const MappingOptions o;  // V_lo -60, V_hi -20
  EXPECT_DOUBLE_EQ(Interface::motor_output(m, -60, -60, o), 0.0);
  EXPECT_DOUBLE_EQ(Interface::motor_output(m, -70, -90, o), 0.0);   // below: clamped to 0
  EXPECT_DOUBLE_EQ(Interface::motor_output(m, -40, -60, o), 0.15);  // inside
  EXPECT_DOUBLE_EQ(Interface::motor_output(m, -20, -60, o), 0.3);   // at the bound
  EXPECT_DOUBLE_EQ(Interface::motor_output(m, 10, -60, o), 0.3);    // past: clamped
  EXPECT_DOUBLE_EQ(Interface::motor_output(m, -20, -20, o), 0.0);   // both sides cancel
  EXPECT_DOUBLE_EQ(Interface::motor_output(m, -60, -30, o), -0.225);
}

TEST(MotorMapping, PaperRangeAndOneSided) {
  MappingOptions paper;
  paper.motor_v_lo = -70;
  MotorChannel m{0, 0, 1, -1, 1};
  EXPECT_DOUBLE_EQ(Interface::motor_output(m, -45, -70, paper), 0.5);
  MotorChannel one{0, 0, -1, -1, 1};
  EXPECT_DOUBLE_EQ(Interface::motor_output(one, -40, -20, MappingOptions{}), 0.5);
}

TEST(Interface, EncodeDecodeOrderAndValidation) {
  SensoryChannel a = pair_channel();
  SensoryChannel b;
  b.observation = 1;
  b.positive = 2;
  b.upper = 1;
  MotorChannel m{0, 3, 4, -1, 1};
  Interface io({a, b}, {m}, {}, 2, 1);
  EXPECT_EQ(io.clamped_neurons(), (std::vector<int>{0, 1, 2}));
  std::vector<double> clamp(3);
  io.encode(std::vector<double>{-1.0, 0.5}, clamp);
  EXPECT_EQ(clamp, (std::vector<double>{-70, -45, -45}));
  std::vector<double> action(1);
  io.decode(std::vector<double>{0, 0, 0, -40, -60}, action);
  EXPECT_DOUBLE_EQ(action[0], 0.5);
  EXPECT_THROW(Interface({a}, {m}, {}, 0, 1), Error);     // observation 0 does not exist
  EXPECT_THROW(Interface({a, a}, {m}, {}, 1, 1), Error);  // one neuron driven twice
  EXPECT_THROW(Interface({a}, {m}, {}, 1, 0), Error);     // action 0 does not exist
}

}  // namespace
}  // namespace ncp
