#include <fmt/format.h>

#include <algorithm>

#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "ncp/error.hpp"
#include "ncp/rollout.hpp"

namespace ncp::cli {
namespace {

struct RunOptions {
  TaskOptions task;
  int episodes = 0;  // 0: the task's success.episodes (100; 1 for the deterministic parking)
  std::uint64_t seed = 1;
  ThreadOption threads;
  bool json = false;
};

int run(RunOptions o) {
  const auto limit = o.threads.apply();
  const Task task = o.task.load_task();
  const Trainable policy = o.task.load_policy(task);
  if (o.episodes == 0) o.episodes = std::max(1, task.success.episodes);
  const Evaluator evaluator(task, policy);
  const auto results = evaluator.episodes(episode_seeds(o.seed, o.episodes));
  const auto returns = training_returns(results);
  const auto env_returns = environment_returns(results);
  const auto stats = summarize(returns);
  const auto env_stats = summarize(env_returns);
  int terminated = 0;
  for (const auto& r : results) terminated += r.terminated;
  const double criterion = task.success.on_environment_return ? env_stats.mean : stats.mean;
  const bool success = criterion >= task.success.threshold;
  if (o.json) {
    nlohmann::json j;
    j["task"] = task.name;
    j["policy"] = policy.is_network() ? to_string(policy.network().spec()) : "circuit";
    j["episodes"] = o.episodes;
    j["seed"] = o.seed;
    j["mean"] = stats.mean;
    j["std"] = stats.std;
    j["min"] = stats.min;
    j["max"] = stats.max;
    j["returns"] = returns;
    j["environment_return"] = {{"mean", env_stats.mean},
                               {"std", env_stats.std},
                               {"min", env_stats.min},
                               {"max", env_stats.max}};
    j["environment_returns"] = env_returns;
    std::vector<int> steps;
    for (const auto& r : results) steps.push_back(r.steps);
    j["steps"] = steps;
    j["terminated"] = terminated;
    j["success_threshold"] = task.success.threshold;
    j["success"] = success;
    j["criterion_return"] = criterion;
    j["description"] = task.description;
    const auto* trap = success ? nullptr : find_trap(task.success, criterion);
    j["trap"] = trap ? nlohmann::json(trap->meaning) : nlohmann::json();
    fmt::print("{}\n", j.dump());
    return 0;
  }
  fmt::print("{}: {} episode{} (seed {})\n", task.name, o.episodes, o.episodes == 1 ? "" : "s",
             o.seed);
  fmt::print("  return       mean {:.4f}  std {:.4f}  min {:.4f}  max {:.4f}\n", stats.mean,
             stats.std, stats.min, stats.max);
  if (task.shaping.kind != ShapingSpec::Kind::none)
    fmt::print("  env return   mean {:.4f}  std {:.4f}  min {:.4f}  max {:.4f}\n", env_stats.mean,
               env_stats.std, env_stats.min, env_stats.max);
  fmt::print("  terminated   {}/{} {} by the environment\n", terminated, o.episodes,
             o.episodes == 1 ? "episode ended" : "episodes ended");
  fmt::print("  success      {} (mean {} return {:.4f} vs threshold {})\n", success ? "yes" : "no",
             task.success.on_environment_return ? "environment" : "training", criterion,
             task.success.threshold);
  if (const auto* trap = success ? nullptr : find_trap(task.success, criterion))
    fmt::print("  stuck in     {}\n", trap->meaning);
  return 0;
}

}  // namespace

void add_run_command(CLI::App& app, Action& action) {
  auto options = std::make_shared<RunOptions>();
  auto* command = app.add_subcommand(
      "run", "Evaluate a circuit (or a network policy) on a task over fresh episodes");
  options->task.add_to(*command);
  command
      ->add_option("--episodes", options->episodes,
                   "Number of episodes (default: the task's success.episodes, 100 for most)")
      ->check(CLI::Range(1, 10000000));
  command->add_option("--seed", options->seed, "Seed of the episode seeds");
  options->threads.add_to(*command);
  command->add_flag("--json", options->json, "Print one JSON object");
  command->callback([options, &action] { action = [options] { return run(*options); }; });
}

}  // namespace ncp::cli
