// Steps ncp's trained mountain-car circuit on observations read from standard input, one
// "position velocity" pair per line, and prints the action and every neuron's potential.
// Links ncp::core only: no environment, no MuJoCo or Box2D.
#include <iostream>
#include <ncp/circuit_io.hpp>
#include <ncp/task.hpp>

int main(int argc, char** argv) try {
  const ncp::Task task = ncp::load_task("mountaincar-gym");
  const ncp::Circuit circuit = ncp::load_circuit_for_task(task, argc > 1 ? argv[1] : "trained");
  ncp::Policy policy = ncp::make_policy(task, circuit, {.observation = 2, .action = 1});
  std::vector<double> observation(2), action(1);
  std::cout.precision(17);
  while (std::cin >> observation[0] >> observation[1]) {
    policy.step(observation, action);  // the first step also does the task's warm-up step
    std::cout << action[0];
    for (const double v : policy.potentials()) std::cout << ' ' << v;
    std::cout << '\n';
  }
} catch (const std::exception& e) {
  std::cerr << "step_circuit: " << e.what() << '\n';
  return 1;
}
