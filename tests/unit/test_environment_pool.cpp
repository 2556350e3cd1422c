// Reused environments: every built-in environment, reset after other episodes, gives exactly
// the episodes of a fresh one, so the evaluators' environment pools cannot change results.
#include <gtest/gtest.h>

#include <memory>

#include "ncp/environment.hpp"
#include "ncp/rollout.hpp"
#include "ncp/task.hpp"
#include "test_support.hpp"

namespace ncp {
namespace {

void expect_same(const std::vector<EpisodeResult>& a, const std::vector<EpisodeResult>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].training_return, b[i].training_return) << "episode " << i;
    EXPECT_EQ(a[i].environment_return, b[i].environment_return) << "episode " << i;
    EXPECT_EQ(a[i].steps, b[i].steps) << "episode " << i;
    EXPECT_EQ(a[i].terminated, b[i].terminated) << "episode " << i;
  }
}

class ReusedEnvironment : public ::testing::TestWithParam<std::string> {};

TEST_P(ReusedEnvironment, GivesTheEpisodesOfAFreshOne) {
  const std::vector<std::string> short_episodes{"horizon=150"};
  const Task task = load_task(GetParam(), short_episodes);
  const Circuit circuit = load_task_circuit(task);
  auto pool = std::make_shared<EnvironmentPool>(environment_factory(task.environment));
  const Evaluator reusing(task, circuit, pool);
  reusing.episodes(episode_seeds(1, 6));  // leaves six used environments in the pool
  const auto seeds = episode_seeds(2, 6);
  const auto again = reusing.episodes(seeds);
  const auto fresh = Evaluator(task, circuit).episodes(seeds);
  expect_same(again, fresh);
  // The single-episode path takes a used one too.
  const auto single = reusing.episode(seeds[3]);
  expect_same({single}, {fresh[3]});
}

INSTANTIATE_TEST_SUITE_P(EveryTask, ReusedEnvironment,
                         ::testing::Values("mountaincar-gym", "invpend-roboschool", "invpend-v5",
                                           "mountaincar-rllab", "cartpole-rllab", "parking",
                                           "parking-4dof"),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           std::string name = param.param;
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

TEST(EnvironmentPool, HandsOutReleasedEnvironmentsBeforeMakingNew) {
  int made = 0;
  EnvironmentPool pool([&made] {
    ++made;
    return make_environment("MountainCarContinuous-v0");
  });
  auto a = pool.acquire();
  auto b = pool.acquire();
  EXPECT_EQ(made, 2);
  Environment* first = a.get();
  pool.release(std::move(a));
  EXPECT_EQ(pool.acquire().get(), first);
  EXPECT_EQ(made, 2);
  EXPECT_EQ(test::error_of([] { EnvironmentPool none{EnvironmentFactory{}}; }),
            "an environment pool needs a factory");
}

}  // namespace
}  // namespace ncp
