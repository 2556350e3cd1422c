// Runs a circuit on a task's own environment for 100 episodes, as `ncp run TASK` does, and
// prints the mean environment return. Links ncp::ncp (environments: MuJoCo, Box2D).
#include <iostream>
#include <ncp/rollout.hpp>

int main(int argc, char** argv) try {
  const ncp::Task task = ncp::load_task(argc > 1 ? argv[1] : "mountaincar-gym");
  const ncp::Evaluator evaluator(task, ncp::load_circuit_for_task(task, argc > 2 ? argv[2] : ""));
  const auto results = evaluator.episodes(ncp::episode_seeds(/*seed=*/1, /*count=*/100));
  const ncp::ReturnStats stats = ncp::summarize(ncp::environment_returns(results));
  std::cout << task.name << ": 100 episodes, mean return " << stats.mean << " +- " << stats.std
            << '\n';
} catch (const std::exception& e) {
  std::cerr << "run_task: " << e.what() << '\n';
  return 1;
}
