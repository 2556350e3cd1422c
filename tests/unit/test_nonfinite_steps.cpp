// A nan or inf from an environment (observation or reward) is an error naming the step, in the
// single-episode loop and in the batched engine alike; it used to give a finite-looking return.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ncp/circuit_io.hpp"
#include "ncp/environment.hpp"
#include "ncp/rollout.hpp"
#include "ncp/task.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

using test::error_of;

// Mountain car's shape (2 observations, 1 action); at step `bad_step` it returns `value` as
// observation[1] (or as the reward), otherwise small finite numbers.
class FaultyEnvironment : public test::MountainCarShaped {
 public:
  FaultyEnvironment(int bad_step, double value, bool in_reward)
      : MountainCarShaped("faulty"), bad_step_(bad_step), value_(value), in_reward_(in_reward) {}
  void reset(std::uint64_t, std::span<double> observation) override {
    step_ = 0;
    observation[0] = -0.5;
    observation[1] = bad_step_ == 0 ? value_ : 0.0;
  }
  StepResult step(std::span<const double>, std::span<double> observation) override {
    ++step_;
    observation[0] = -0.5;
    observation[1] = step_ == bad_step_ && !in_reward_ ? value_ : 0.001;
    return {step_ == bad_step_ && in_reward_ ? value_ : -0.1, false, false};
  }

 private:
  int bad_step_;
  double value_;
  bool in_reward_;
  int step_ = 0;
};

TEST(NonFiniteSteps, AnEnvironmentsNanOrInfIsAnErrorNamingTheStep) {
  const Task task = load_task("mountaincar-gym", std::vector<std::string>{"horizon=20"});
  const Circuit circuit = load_circuit("tw");
  struct Case {
    int step;
    double value;
    bool in_reward;
    std::string expected;
  } cases[] = {
      {3, std::nan(""), false, "step 3 of the episode with seed 7: observation[1] is nan"},
      {0, HUGE_VAL, false, "step 0 of the episode with seed 7: observation[1] is inf"},
      {5, -HUGE_VAL, true, "step 5 of the episode with seed 7: the reward is -inf"},
      {1, std::nan(""), true, "step 1 of the episode with seed 7: the reward is nan"},
  };
  for (const auto& c : cases) {
    const EnvironmentFactory factory = [c] {
      return std::make_unique<FaultyEnvironment>(c.step, c.value, c.in_reward);
    };
    const Evaluator evaluator(task, circuit, factory);
    const auto single = error_of([&] { evaluator.episode(7); });
    EXPECT_THAT(single, HasSubstr(c.expected));
    EXPECT_TRUE(single.starts_with("faulty: step ")) << single;
    const auto reference = error_of([&] { evaluator.reference_episode(7); });
    EXPECT_THAT(reference, HasSubstr(c.expected));
    // The batched engine, several lanes at once.
    const std::vector<std::uint64_t> seeds{1, 2, 7, 4, 5};
    const auto batched = error_of([&] { evaluator.episodes(seeds); });
    EXPECT_THAT(batched, HasSubstr(c.expected.substr(0, 7)));
    EXPECT_THAT(batched, HasSubstr(c.expected.substr(c.expected.find(':'))));
  }
  // Finite values run as before.
  const EnvironmentFactory fine = [] { return std::make_unique<FaultyEnvironment>(-1, 0, false); };
  EXPECT_NEAR(Evaluator(task, circuit, fine).episode(7).environment_return, -2.0, 1e-9);
}

}  // namespace
}  // namespace ncp
