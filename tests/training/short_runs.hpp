#pragma once
// Short training runs shared by the trainer's tests (test_train.cpp, test_train_resume.cpp).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ncp/search.hpp"
#include "ncp/task.hpp"
#include "test_support.hpp"

namespace ncp::test {

// small_task() with method "restarts" and a patience so short that its runs restart often
// (the threshold is out of reach, so no run counts as solved).
inline Task restarting_task(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> set{"search.method=restarts", "search.restart_patience=5",
                               "search.eval_interval=5", "success.threshold=1e9"};
  set.insert(set.end(), extra.begin(), extra.end());
  return small_task(set);
}

// One agent for `iterations` iterations, writing to `out` (empty: nothing on disk).
inline TrainOptions one_agent(int iterations, const std::filesystem::path& out = {},
                              std::uint64_t seed = 1) {
  TrainOptions o;
  o.agents = 1;
  o.iterations = iterations;
  o.seed = seed;
  o.out_dir = out;
  return o;
}

// A short pendulum search in which episodes end at different steps (the poles of poor
// candidates fall early), so that early rejection stops many estimates.
inline Task pendulum_task(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> set{"horizon=200",
                               "objective.rollouts=8",
                               "objective.filter=4",
                               "search.eval_interval=10",
                               "search.eval_episodes=4",
                               "search.stall_limit=5",
                               "success.episodes=4",
                               "search.method=restarts",
                               "search.restart_patience=20"};
  set.insert(set.end(), extra.begin(), extra.end());
  return load_task("invpend-roboschool", set);
}

}  // namespace ncp::test
