#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "ncp/report.hpp"

namespace ncp::cli {
namespace {

struct ReproduceCliOptions {
  bool quick = false, full = false, tiny = false, no_filter_study = false;
  double budget_scale = 1.0;
  std::vector<std::string> tasks;
  std::string out = "reproduce";
  std::uint64_t seed = 1;
  ThreadOption threads;
  std::string reference = "../shared/reference";
};

int reproduce_command(const ReproduceCliOptions& o) {
  const auto limit = o.threads.apply();
  report::ReproduceOptions options;
  options.budget = o.full   ? report::Budget::full
                   : o.tiny ? report::Budget::tiny
                            : report::Budget::quick;
  options.budget_scale = o.budget_scale;
  options.tasks = o.tasks;
  options.out_dir = o.out;
  options.seed = o.seed;
  options.filter_study = !o.no_filter_study;
  options.reference_dir = o.reference;
  const auto report = report::reproduce(options, [](const std::string& line) {
    fmt::print("{}\n", line);
    std::fflush(stdout);
  });
  fmt::print("open {} in a browser\n", report.string());
  return 0;
}

}  // namespace

void add_reproduce_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<ReproduceCliOptions>();
  auto* command = app.add_subcommand(
      "reproduce",
      "Run the paper's experiments (Table 2, Fig. 5, Fig. 6) and write an HTML report with the "
      "data behind every picture");
  auto* quick = command->add_flag("--quick", o->quick,
                                  "Reduced budget, about 15 minutes on 2 cores (the default)");
  auto* full = command->add_flag("--full", o->full,
                                 "The paper's budgets (Table S3): 12 agents, 20,000-50,000 "
                                 "iterations per task; days on 2 cores");
  auto* tiny = command->add_flag("--tiny", o->tiny,
                                 "A smoke-test budget of a few iterations (for tests; the "
                                 "numbers mean nothing)");
  quick->excludes(full)->excludes(tiny);
  full->excludes(tiny);
  command
      ->add_option("--budget-scale", o->budget_scale,
                   "Multiply the chosen budget's iterations by this factor")
      ->check(CLI::PositiveNumber);
  command
      ->add_option("--tasks", o->tasks,
                   "Comma-separated tasks (default: the paper's five that are built in)")
      ->delimiter(',');
  command->add_option("--out", o->out,
                      "Report directory (default: reproduce); an interrupted "
                      "run continues where it stopped");
  command->add_option("--seed", o->seed, "Seed of every training run");
  o->threads.add_to(*command);
  command->add_option("--reference", o->reference,
                      "Directory of the original release's circuits: parking starts from its "
                      "parking_tw_13neurons.bnn as in the paper when it is there (default: "
                      "../shared/reference)");
  command->add_flag("--no-filter-study", o->no_filter_study,
                    "Skip the filter-size study (Fig. 5F)");
  command->callback([o, &action] { action = [o] { return reproduce_command(*o); }; });
}

}  // namespace ncp::cli
