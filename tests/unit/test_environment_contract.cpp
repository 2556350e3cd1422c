// The contract every registered environment keeps (environment.hpp), checked once for all of
// them: sizes and bounds agree, the same seed and actions give the same episode in another
// instance, values stay finite, and time limits are honoured. The per-environment tests check
// the dynamics of each against its spec.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "ncp/environment.hpp"

namespace ncp {
namespace {

std::vector<std::string> registered() {
  std::vector<std::string> names;
  for (const auto& info : environment_list()) names.emplace_back(info.name);
  return names;
}

// A deterministic action sequence that sweeps each action's range.
void action_at(int step, const std::vector<Bounds>& bounds, std::vector<double>& action) {
  for (std::size_t i = 0; i < action.size(); ++i) {
    const double wave = std::sin(0.07 * step + 1.3 * static_cast<double>(i));
    action[i] = bounds[i].lower + (bounds[i].upper - bounds[i].lower) * 0.5 * (1 + wave);
  }
}

struct Trajectory {
  std::vector<std::vector<double>> observations;
  std::vector<double> rewards;
  bool ended = false;
};

Trajectory run(Environment& env, std::uint64_t seed, int steps) {
  Trajectory t;
  std::vector<double> observation(static_cast<std::size_t>(env.observation_size()));
  std::vector<double> action(static_cast<std::size_t>(env.action_size()));
  const auto bounds = env.action_bounds();
  env.reset(seed, observation);
  t.observations.push_back(observation);
  for (int s = 0; s < steps && !t.ended; ++s) {
    action_at(s, bounds, action);
    const auto result = env.step(action, observation);
    t.observations.push_back(observation);
    t.rewards.push_back(result.reward);
    t.ended = result.terminated || result.truncated;
  }
  return t;
}

class EnvironmentContract : public ::testing::TestWithParam<std::string> {};

TEST_P(EnvironmentContract, SizesAndBoundsAgree) {
  const auto env = make_environment(GetParam());
  EXPECT_EQ(env->name(), GetParam());
  ASSERT_GT(env->observation_size(), 0);
  ASSERT_GT(env->action_size(), 0);
  EXPECT_EQ(env->observation_bounds().size(), static_cast<std::size_t>(env->observation_size()));
  EXPECT_EQ(env->action_bounds().size(), static_cast<std::size_t>(env->action_size()));
  for (const auto& b : env->action_bounds()) {
    EXPECT_TRUE(std::isfinite(b.lower) && std::isfinite(b.upper));
    EXPECT_LT(b.lower, b.upper);
  }
  for (const auto& b : env->observation_bounds()) EXPECT_LT(b.lower, b.upper);
  EXPECT_GE(env->time_limit(), 0);
}

// Each built-in environment names every observation (the legends of reports use them), once.
TEST_P(EnvironmentContract, NamesEveryObservationOnce) {
  const auto env = make_environment(GetParam());
  const auto names = env->observation_names();
  ASSERT_EQ(names.size(), static_cast<std::size_t>(env->observation_size()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_FALSE(names[i].empty()) << "observation " << i;
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(names[i], names[j]);
  }
}

// Each built-in environment names the scene reports draw it as (no string matching on names),
// with as many observations as the scene reads; only the rover's scene has landmarks.
TEST_P(EnvironmentContract, NamesItsScene) {
  const auto env = make_environment(GetParam());
  EXPECT_NE(env->scene(), Scene::none);
  EXPECT_GE(env->observation_size(), env->scene() == Scene::rllab_cart_pole ? 3 : 2);
  EXPECT_EQ(env->landmarks().empty(), env->scene() != Scene::rover);
}

TEST_P(EnvironmentContract, TheSameSeedAndActionsGiveTheSameEpisodeAnywhere) {
  const auto a = make_environment(GetParam());
  const auto b = make_environment(GetParam());
  const auto first = run(*a, 9, 300);
  run(*b, 4, 57);  // another episode first: an instance carries nothing over
  const auto second = run(*b, 9, 300);
  EXPECT_EQ(first.observations, second.observations);
  EXPECT_EQ(first.rewards, second.rewards);
  EXPECT_EQ(first.ended, second.ended);
}

TEST_P(EnvironmentContract, ValuesStayFinite) {
  const auto env = make_environment(GetParam());
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const auto t = run(*env, seed, 400);
    for (const auto& observation : t.observations)
      for (double v : observation) ASSERT_TRUE(std::isfinite(v)) << "seed " << seed;
    for (double r : t.rewards) ASSERT_TRUE(std::isfinite(r)) << "seed " << seed;
  }
}

TEST_P(EnvironmentContract, AnEnvironmentWithATimeLimitTruncatesThere) {
  const auto env = make_environment(GetParam());
  const int limit = env->time_limit();
  if (limit == 0) GTEST_SKIP() << GetParam() << " has no time limit of its own";
  // Zero force where the action range allows it, else its middle: the episode may still end
  // earlier (a pole falls), but never later than the limit.
  std::vector<double> observation(static_cast<std::size_t>(env->observation_size()));
  std::vector<double> action(static_cast<std::size_t>(env->action_size()));
  const auto bounds = env->action_bounds();
  for (std::size_t i = 0; i < action.size(); ++i)
    action[i] = bounds[i].contains(0.0) ? 0.0 : 0.5 * (bounds[i].lower + bounds[i].upper);
  env->reset(1, observation);
  int steps = 0;
  StepResult result;
  do {
    result = env->step(action, observation);
    ++steps;
  } while (!result.terminated && !result.truncated && steps <= limit);
  EXPECT_LE(steps, limit);
  if (result.truncated) {
    EXPECT_EQ(steps, limit);
  }
}

INSTANTIATE_TEST_SUITE_P(Every, EnvironmentContract, ::testing::ValuesIn(registered()),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           std::string name;
                           for (char c : param.param)
                             name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                           return name;
                         });

}  // namespace
}  // namespace ncp
