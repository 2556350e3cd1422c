#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "csv.hpp"
#include "ncp/rollout.hpp"

namespace ncp::cli {
namespace {

std::vector<std::string> numbered(std::string_view prefix, int count) {
  std::vector<std::string> names;
  for (int i = 0; i < count; ++i) names.push_back(fmt::format("{}{}", prefix, i));
  return names;
}

void append(std::vector<std::string>& to, const std::vector<std::string>& more) {
  to.insert(to.end(), more.begin(), more.end());
}

struct SimulateOptions {
  TaskOptions task;
  std::string observations, out = "-";
  bool no_warmup = false;
};

int simulate(const SimulateOptions& o) {
  const Task task = o.task.load_task();
  const Circuit circuit = o.task.load_circuit(task);
  const auto env = make_environment(task.environment);
  Policy policy(circuit, make_interface(task, circuit, env->sizes()), task.solver,
                task.warmup_step && !o.no_warmup);
  const auto rows = read_numeric_csv(o.observations, env->observation_size());
  std::vector<double> action(env->action_size());
  CsvWriter out(o.out);
  std::vector<std::string> header{"step"};
  append(header, numbered("action", env->action_size()));
  append(header, Trainable(circuit).activity_names());
  out.header(header);
  std::vector<double> values;
  for (std::size_t t = 0; t < rows.size(); ++t) {
    policy.step(rows[t], action);
    values.assign(1, static_cast<double>(t + 1));
    values.insert(values.end(), action.begin(), action.end());
    values.insert(values.end(), policy.potentials().begin(), policy.potentials().end());
    out.row(values);
  }
  out.close();
  return 0;
}

// The lowest and highest of a series of values.
struct Extremes {
  double lowest = std::numeric_limits<double>::infinity();
  double highest = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lowest = std::min(lowest, v);
    highest = std::max(highest, v);
  }
};

// How an episode used each action: the share of steps pushing each way and the range, which
// tells, e.g., a mountain-car pump that pushes both ways from one that pushes one way only.
class ActionUse {
 public:
  explicit ActionUse(std::size_t actions) : actions_(actions) {}
  void add(std::span<const double> action) {
    ++steps_;
    for (std::size_t i = 0; i < actions_.size(); ++i) {
      auto& a = actions_[i];
      a.positive += action[i] > 0;
      a.negative += action[i] < 0;
      a.range.add(action[i]);
    }
  }
  void print() const {
    if (steps_ == 0) return;
    for (std::size_t i = 0; i < actions_.size(); ++i) {
      const auto& a = actions_[i];
      fmt::print(
          "  action{}: > 0 on {:.1f} % of the steps, < 0 on {:.1f} %, from {:.4g} to {:.4g}\n", i,
          100.0 * a.positive / steps_, 100.0 * a.negative / steps_, a.range.lowest,
          a.range.highest);
    }
  }

 private:
  struct Use {
    int positive = 0, negative = 0;
    Extremes range;
  };
  std::vector<Use> actions_;
  int steps_ = 0;
};

// Where each motor neuron's potential spent the episode against the motor mapping's range:
// outside it the mapping is flat, so there the neuron does not move its action (the idle
// neuron of a one-sided mountain-car pump sits below the range).
class MotorNeuronUse {
 public:
  MotorNeuronUse(const Task& task, const Trainable& policy)
      : low_(task.mapping.motor_v_lo), high_(task.mapping.motor_v_hi) {
    if (policy.is_network()) return;
    const auto names = policy.activity_names();
    for (const auto& m : task.motor)
      for (const auto& [name, sign] : {std::pair{m.positive, '+'}, std::pair{m.negative, '-'}}) {
        const auto it = std::find(names.begin(), names.end(), name);
        if (name.empty() || it == names.end()) continue;
        neurons_.push_back(
            {name,
             fmt::format("{}{} {}", m.projected ? "output " : "action", m.action, sign),
             static_cast<std::size_t>(it - names.begin()),
             0,
             0,
             {}});
      }
  }
  void add(std::span<const double> potentials) {
    ++steps_;
    for (auto& n : neurons_) {
      const double v = potentials[n.index];
      n.below += v < low_;
      n.above += v > high_;
      n.range.add(v);
    }
  }
  void print() const {
    if (steps_ == 0) return;
    for (const auto& n : neurons_)
      fmt::print(
          "  {} ({}): {:.2f} to {:.2f} mV; below the motor range [{:g}, {:g}] mV on {:.1f} % of "
          "the steps, above it on {:.1f} %\n",
          n.name, n.drives, n.range.lowest, n.range.highest, low_, high_, 100.0 * n.below / steps_,
          100.0 * n.above / steps_);
  }

 private:
  struct Neuron {
    std::string name, drives;
    std::size_t index = 0;
    int below = 0, above = 0;
    Extremes range;
  };
  double low_, high_;
  std::vector<Neuron> neurons_;
  int steps_ = 0;
};

struct TraceOptions {
  TaskOptions task;
  std::uint64_t seed = 1;
  std::string out = "-";
};

int trace(const TraceOptions& o) {
  const Task task = o.task.load_task();
  const Trainable policy = o.task.load_policy(task);
  const Evaluator evaluator(task, policy);
  CsvWriter out(o.out);
  std::vector<std::string> header{"step"};
  append(header, numbered("obs", evaluator.sizes().observation));
  append(header, numbered("action", evaluator.sizes().action));
  append(header, {"reward", "training_reward"});
  append(header, policy.activity_names());
  out.header(header);
  std::vector<double> values;
  ActionUse use(evaluator.sizes().action);
  MotorNeuronUse motors(task, policy);
  const auto result = evaluator.episode(o.seed, [&](const StepRecord& r) {
    use.add(r.action);
    motors.add(r.potentials);
    values.assign(1, r.step);
    values.insert(values.end(), r.observation.begin(), r.observation.end());
    values.insert(values.end(), r.action.begin(), r.action.end());
    values.push_back(r.reward);
    values.push_back(r.training_reward);
    values.insert(values.end(), r.potentials.begin(), r.potentials.end());
    out.row(values);
  });
  out.close();
  if (o.out != "-") {
    fmt::print("{}: {} steps, return {:.4f} (environment {:.4f}){}, written to {}\n", task.name,
               result.steps, result.training_return, result.environment_return,
               result.terminated ? ", terminated" : "", o.out);
    use.print();
    motors.print();
  }
  return 0;
}

}  // namespace

void add_simulate_command(CLI::App& app, Action& action) {
  auto options = std::make_shared<SimulateOptions>();
  auto* command = app.add_subcommand(
      "simulate", "Run a circuit open loop on recorded observations (one CSV row per step)");
  options->task.add_to(*command);
  command
      ->add_option("--observations", options->observations,
                   "CSV of observation vectors, one row per environment step (header allowed)")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("--out", options->out, "Output CSV (default: stdout)");
  command->add_flag("--no-warmup", options->no_warmup,
                    "Skip the task's warm-up policy step on the first row");
  command->callback([options, &action] { action = [options] { return simulate(*options); }; });
}

void add_trace_command(CLI::App& app, Action& action) {
  auto options = std::make_shared<TraceOptions>();
  auto* command = app.add_subcommand(
      "trace", "Record one closed-loop episode: observations, actions, rewards, potentials");
  options->task.add_to(*command);
  command->add_option("--seed", options->seed, "Seed of the episode's environment");
  command->add_option("--out", options->out, "Output CSV (default: stdout)");
  command->callback([options, &action] { action = [options] { return trace(*options); }; });
}

}  // namespace ncp::cli
