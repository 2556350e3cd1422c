// `ncp evaluate TASK --population FILE`: the objective estimates of many parameter vectors,
// for an optimiser outside ncp that writes its candidates to a file and reads their scores.
#include <fmt/format.h>

#include <algorithm>
#include <memory>

#include "commands.hpp"
#include "csv.hpp"
#include "ncp/population.hpp"

namespace ncp::cli {
namespace {

struct EvaluateOptions {
  TaskOptions task;
  std::string population;
  std::string out = "-";
  int episodes = 0;  // 0: the task's objective.rollouts
  std::uint64_t seed = 0;
  bool common_seeds = false;
  ThreadOption threads;
};

int evaluate(const EvaluateOptions& o) {
  const auto limit = o.threads.apply();
  const Task task = o.task.load_task();
  const Circuit circuit = population_circuit(task, o.task.load_circuit(task));
  const ParameterTable thetas = read_population_file(o.population);
  check_population(thetas, circuit, o.population);  // errors name the file, not "population"
  PopulationOptions options;
  options.episodes = o.episodes;
  options.seed = o.seed;
  options.common_seeds = o.common_seeds;
  const auto objectives = evaluate_population(task, circuit, thetas, options);
  CsvWriter out(o.out);
  out.header({"candidate", "objective"});
  for (std::size_t r = 0; r < objectives.size(); ++r)
    out.row({static_cast<double>(r), objectives[r]});
  out.close();
  if (o.out != "-") {
    const auto best = std::max_element(objectives.begin(), objectives.end()) - objectives.begin();
    fmt::print(
        "{}: {} candidates x {} episodes (seed {}), best objective {:.4f} (candidate {}), "
        "written to {}\n",
        task.name, objectives.size(), o.episodes > 0 ? o.episodes : task.objective.rollouts, o.seed,
        objectives[static_cast<std::size_t>(best)], best, o.out);
  }
  return 0;
}

}  // namespace

void add_evaluate_command(CLI::App& app, Action& action) {
  auto options = std::make_shared<EvaluateOptions>();
  auto* command = app.add_subcommand(
      "evaluate",
      "Objective estimates of parameter vectors (one per row of a .npy or CSV file), as the "
      "trainer scores a candidate");
  options->task.add_to(*command);
  command
      ->add_option("--population", options->population,
                   "A 2-D float64 .npy file or a CSV file: one parameter vector of the circuit "
                   "per row (rows and columns count from 0 in messages)")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("--out", options->out,
                      "Output CSV: candidate,objective per row (default: stdout)");
  command
      ->add_option("--episodes", options->episodes,
                   "Episodes per candidate (default: the task's objective.rollouts)")
      ->check(CLI::Range(1, 1000000));
  command->add_option("--seed", options->seed,
                      "Seed of every candidate's episodes (candidate i runs the episodes of "
                      "`ncp run --seed` with a seed derived from it and i)");
  command->add_flag("--common-seeds", options->common_seeds,
                    "Every candidate on the same episodes (those of `ncp run --seed SEED`)");
  options->threads.add_to(*command);
  command->callback([options, &action] { action = [options] { return evaluate(*options); }; });
}

}  // namespace ncp::cli
