// `ncp bench`: the fast engine against the scalar reference, measured in the same process.
//
// The reference is ncp::Solver: the original release's per-neuron loop (for each neuron, its
// incoming synapses, sigmoid with std::exp, numerator and denominator, then a second phase
// writing every potential). Every figure is a median over repeats; ratios are taken between
// measurements of this run, so a busy machine shifts both sides alike.
#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "ncp/engine.hpp"
#include "ncp/error.hpp"
#include "ncp/generate.hpp"
#include "ncp/random.hpp"
#include "ncp/rollout.hpp"

namespace ncp::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct BenchOptions {
  TaskOptions task;
  std::string isa;  // empty: the widest this CPU has
  int lanes = 0;    // 0: the task's rollouts N
  // Many short timings rather than a few long ones: the median of short ones is robust to
  // other processes taking the core now and then.
  int steps = 2'000;
  int estimates = 2;
  int repeats = 21;
  bool quick = false;
  bool json = false;
};

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

template <class F>
double median_seconds(int repeats, F&& run) {
  std::vector<double> times;
  for (int r = 0; r < repeats; ++r) {
    const auto start = Clock::now();
    run();
    times.push_back(seconds_since(start));
  }
  return median(times);
}

// Sensory potentials of a slow random walk in [-70, 0] mV, per step and lane (precomputed so
// that generating them is not timed).
class InputTable {
 public:
  InputTable(std::size_t clamped, int lanes, int steps = 512)
      : clamped_(clamped), lanes_(lanes), steps_(steps) {
    Random random(42);
    values_.resize(clamped * static_cast<std::size_t>(lanes) * static_cast<std::size_t>(steps));
    std::vector<double> v(clamped * static_cast<std::size_t>(lanes), -50.0);
    for (std::size_t t = 0, at = 0; t < static_cast<std::size_t>(steps); ++t)
      for (double& x : v) values_[at++] = x = std::clamp(x + 3.0 * random.normal(), -70.0, 0.0);
  }
  std::span<const double> at(int step, int lane) const {
    const auto row = static_cast<std::size_t>(step % steps_) * static_cast<std::size_t>(lanes_);
    return {values_.data() + (row + static_cast<std::size_t>(lane)) * clamped_, clamped_};
  }

 private:
  std::size_t clamped_;
  int lanes_, steps_;
  std::vector<double> values_;
};

// Which machine: the first CPU's model name, family and model (from /proc/cpuinfo where there
// is one) and the number of hardware threads, recorded with every benchmark.
nlohmann::json machine() {
  std::map<std::string, std::string> first_cpu;
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line) && !line.empty();) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const auto key = line.substr(0, line.find_last_not_of(" \t", colon - 1) + 1);
    const auto value_at = line.find_first_not_of(' ', colon + 1);
    first_cpu[key] = value_at == std::string::npos ? "" : line.substr(value_at);
  }
  std::string cpu = first_cpu.count("model name") ? first_cpu["model name"] : "unknown";
  if (first_cpu.count("cpu family") && first_cpu.count("model"))
    cpu += fmt::format(" (family {}, model {})", first_cpu["cpu family"], first_cpu["model"]);
  return {{"cpu", cpu}, {"hardware_threads", std::thread::hardware_concurrency()}};
}

// A timer returns the ns per environment step (and lane) of one short timing.
using Timer = std::function<double()>;

Timer reference_timer(const Circuit& circuit, const std::vector<int>& clamped,
                      const SolverOptions& options, const BenchOptions& o) {
  struct State {
    Solver solver;
    InputTable table;
    std::vector<double> v, scratch;
  };
  auto st = std::make_shared<State>(
      State{Solver(circuit, clamped, options), InputTable(clamped.size(), 1),
            std::vector<double>(static_cast<std::size_t>(circuit.size())),
            std::vector<double>(static_cast<std::size_t>(circuit.size()))});
  return [st, steps = o.steps] {
    const auto start = Clock::now();
    st->solver.reset(st->v);
    for (int t = 0; t < steps; ++t) st->solver.advance(st->v, st->table.at(t, 0), st->scratch);
    return seconds_since(start) * 1e9 / steps;
  };
}

Timer batched_timer(std::shared_ptr<BatchSolver> batch, int lanes, const BenchOptions& o);

// Batched with a circuit per lane (LaneCircuits::per_lane), each lane another agent's circuit.
Timer per_lane_timer(const Circuit& circuit, const std::vector<int>& clamped,
                     const CompiledCircuit& compiled, Isa isa, int lanes, const BenchOptions& o) {
  auto batch = std::make_shared<BatchSolver>(compiled, lanes, isa, LaneCircuits::per_lane);
  for (int lane = 0; lane < lanes; ++lane)
    batch->set_circuit(
        lane, CompiledCircuit(with_parameters_drawn(circuit, static_cast<std::uint64_t>(lane)),
                              clamped, compiled.options()));
  return batched_timer(batch, lanes, o);
}

Timer batched_timer(const CompiledCircuit& compiled, Isa isa, int lanes, const BenchOptions& o) {
  return batched_timer(std::make_shared<BatchSolver>(compiled, lanes, isa), lanes, o);
}

Timer batched_timer(std::shared_ptr<BatchSolver> batch, int lanes, const BenchOptions& o) {
  const CompiledCircuit& compiled = batch->circuit();
  auto table = std::make_shared<InputTable>(compiled.clamped().size(), lanes);
  const int steps = std::max(1, o.steps / std::max(1, lanes / 4));
  return [batch, table, lanes, steps] {
    const auto start = Clock::now();
    for (int lane = 0; lane < lanes; ++lane) batch->reset(lane);
    for (int t = 0; t < steps; ++t) {
      for (int lane = 0; lane < lanes; ++lane) batch->set_inputs(lane, table->at(t, lane));
      batch->advance(lanes);
    }
    return seconds_since(start) * 1e9 / (static_cast<double>(steps) * lanes);
  };
}

Timer single_timer(const CompiledCircuit& compiled, Isa isa, const BenchOptions& o) {
  auto solver = std::make_shared<RealtimeSolver>(compiled, isa);
  auto table = std::make_shared<InputTable>(compiled.clamped().size(), 1);
  return [solver, table, steps = o.steps] {
    const auto start = Clock::now();
    solver->reset();
    for (int t = 0; t < steps; ++t) solver->advance(table->at(t, 0));
    return seconds_since(start) * 1e9 / steps;
  };
}

// The timers run in turn, round after round, so that a ratio compares timings taken moments
// apart: on a shared host whose speed drifts both sides of a ratio move together.
struct Interleaved {
  std::vector<std::vector<double>> ns;  // [timer][round]
  double median_ns(std::size_t timer) const { return median(ns[timer]); }
  // Median over rounds of timer a's time over timer b's.
  double median_ratio(std::size_t a, std::size_t b) const {
    std::vector<double> ratios;
    for (std::size_t r = 0; r < ns[a].size(); ++r) ratios.push_back(ns[a][r] / ns[b][r]);
    return median(ratios);
  }
};

Interleaved interleave(int repeats, const std::vector<Timer>& timers) {
  Interleaved out;
  out.ns.resize(timers.size());
  for (int r = 0; r < repeats; ++r)
    for (std::size_t t = 0; t < timers.size(); ++t) out.ns[t].push_back(timers[t]());
  return out;
}

struct SingleStats {
  double mean_ns = 0, p50_ns = 0, p99_ns = 0, max_ns = 0, clock_ns = 0;
  bool register_kernel = false;
};

// The single-rollout solver's distribution from timing every step by itself (which adds one
// clock reading, reported as clock_ns); its mean comes from single_timer.
SingleStats single_stats(const CompiledCircuit& compiled, Isa isa, const BenchOptions& o) {
  RealtimeSolver solver(compiled, isa);
  const InputTable table(compiled.clamped().size(), 1);
  SingleStats st;
  st.register_kernel = solver.uses_register_kernel();
  std::vector<double> each(static_cast<std::size_t>(std::max(o.steps, 20'000))), clock(each.size());
  solver.reset();
  for (std::size_t t = 0; t < each.size(); ++t) {
    const auto start = Clock::now();
    solver.advance(table.at(static_cast<int>(t), 0));
    each[t] = std::chrono::duration<double, std::nano>(Clock::now() - start).count();
  }
  for (double& c : clock) {
    const auto start = Clock::now();
    c = std::chrono::duration<double, std::nano>(Clock::now() - start).count();
  }
  st.clock_ns = median(clock);
  std::sort(each.begin(), each.end());
  st.p50_ns = each[each.size() / 2];
  st.p99_ns = each[each.size() * 99 / 100];
  st.max_ns = each.back();
  return st;
}

// Timers of full objective estimates (circuit + environment): ns per environment step, all
// rollouts counted. `threads` limits the process for the timing's duration.
Timer estimates_timer(const Task& task, const Circuit& circuit, Isa isa, int threads,
                      const BenchOptions& o, double* mean_return = nullptr) {
  auto evaluator = std::make_shared<Evaluator>(task, circuit);
  return [evaluator, &task, isa, threads, estimates = o.estimates, mean_return] {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    long steps = 0;
    double total = 0;
    const auto start = Clock::now();
    for (int e = 0; e < estimates; ++e) {
      const auto seeds = episode_seeds(static_cast<std::uint64_t>(e), task.objective.rollouts);
      for (const auto& r : evaluator->episodes(seeds, isa)) {
        steps += r.steps;
        total += r.training_return;
      }
    }
    const double ns = seconds_since(start) * 1e9 / static_cast<double>(steps);
    if (mean_return)
      *mean_return = total / (static_cast<double>(estimates) * task.objective.rollouts);
    return ns;
  };
}

// The trainer's load: 4 agents' independent streams of estimates in parallel on `threads`,
// each estimate one SIMD batch on its agent's thread, as train() runs them.
Timer agents_timer(const Task& task, const Circuit& circuit, Isa isa, int threads,
                   const BenchOptions& o) {
  constexpr int agents = 4;
  auto evaluator = std::make_shared<Evaluator>(task, circuit);
  // Several estimates per agent: with one each, the slowest agent leaves a thread idle.
  return [evaluator, &task, isa, threads, estimates = 2 * o.estimates] {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    std::vector<long> steps(agents);
    const auto start = Clock::now();
    tbb::parallel_for(0, agents, [&](int a) {
      for (int e = 0; e < estimates; ++e)
        for (const auto& r :
             evaluator->episodes(episode_seeds(derive_seed(5, {std::uint64_t(a), std::uint64_t(e)}),
                                               task.objective.rollouts),
                                 isa, 1))
          steps[static_cast<std::size_t>(a)] += r.steps;
    });
    long total = 0;
    for (long n : steps) total += n;
    return seconds_since(start) * 1e9 / static_cast<double>(total);
  };
}

// Reference estimates: one estimate's episodes on ncp::Solver, one thread.
Timer reference_estimates_timer(const Task& task, const Circuit& circuit) {
  auto evaluator = std::make_shared<Evaluator>(task, circuit);
  return [evaluator, &task] {
    long steps = 0;
    const auto start = Clock::now();
    for (auto seed : episode_seeds(0, task.objective.rollouts))
      steps += evaluator->reference_episode(seed).steps;
    return seconds_since(start) * 1e9 / static_cast<double>(steps);
  };
}

// Per-step timings of the kernels: the reference, batched (best kernels), a single rollout,
// then batched per kernel set, timed in turn on one thread.
nlohmann::json kernel_timings(const Circuit& circuit, const std::vector<int>& clamped,
                              const Task& task, const CompiledCircuit& compiled, Isa isa, int lanes,
                              const BenchOptions& o) {
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const auto isas = supported_isas();
  // The other precision's batched kernels, for comparison in the same run.
  SolverOptions other = task.solver;
  other.precision = other.precision == Precision::float32 ? Precision::float64 : Precision::float32;
  const CompiledCircuit compiled_other(circuit, clamped, other);
  std::vector<Timer> timers{reference_timer(circuit, clamped, task.solver, o),
                            batched_timer(compiled, isa, lanes, o), single_timer(compiled, isa, o),
                            batched_timer(compiled_other, isa, lanes, o)};
  for (Isa each : isas) timers.push_back(batched_timer(compiled, each, lanes, o));
  // Four agents' estimates in shared blocks, as ncp train --lane-sharing on steps them.
  const bool per_lane = task.solver.precision == Precision::float32;
  const int shared_lanes = 4 * lanes;
  if (per_lane) timers.push_back(per_lane_timer(circuit, clamped, compiled, isa, shared_lanes, o));
  const auto t = interleave(o.repeats, timers);
  nlohmann::json j;
  j["reference"] = {{"ns_per_step", t.median_ns(0)}};
  j["batched"] = {{"lanes", lanes},
                  {"precision", to_string(task.solver.precision)},
                  {"ns_per_step", t.median_ns(1)},
                  {"speedup", t.median_ratio(0, 1)}};
  j["batched_other_precision"] = {{"precision", to_string(other.precision)},
                                  {"ns_per_step", t.median_ns(3)},
                                  {"speedup", t.median_ratio(0, 3)}};
  for (std::size_t i = 0; i < isas.size(); ++i)
    j["batched_by_isa"][std::string(to_string(isas[i]))] = {{"ns_per_step", t.median_ns(4 + i)},
                                                            {"speedup", t.median_ratio(0, 4 + i)}};
  const std::size_t last = timers.size() - 1;
  j["batched_per_lane"] = per_lane ? nlohmann::json{{"lanes", shared_lanes},
                                                    {"ns_per_step", t.median_ns(last)},
                                                    {"speedup", t.median_ratio(0, last)}}
                                   : nlohmann::json();
  const auto single = single_stats(compiled, isa, o);
  j["single"] = {{"ns_per_step", t.median_ns(2)},
                 {"p50_ns", single.p50_ns},
                 {"p99_ns", single.p99_ns},
                 {"max_ns", single.max_ns},
                 {"clock_ns", single.clock_ns},
                 {"speedup", t.median_ratio(0, 2)},
                 {"register_kernel", single.register_kernel}};
  return j;
}

// Environment steps per second of whole objective estimates: the reference, the engine on 1
// thread and on all, and 4 agents likewise.
nlohmann::json estimate_timings(const Task& task, const Circuit& circuit, Isa isa, int threads,
                                const BenchOptions& o) {
  double mean_return = 0;
  const std::vector<Timer> timers{reference_estimates_timer(task, circuit),
                                  estimates_timer(task, circuit, isa, 1, o, &mean_return),
                                  estimates_timer(task, circuit, isa, threads, o),
                                  agents_timer(task, circuit, isa, 1, o),
                                  agents_timer(task, circuit, isa, threads, o)};
  const int rounds = (o.repeats + 1) / 2;  // each round times a reference estimate
  const auto t = interleave(rounds, timers);
  const auto rate = [&t](std::size_t timer) { return 1e9 / t.median_ns(timer); };
  return {{"rollouts", task.objective.rollouts},
          {"mean_return", mean_return},
          {"steps_per_second", rate(1)},
          {"reference_steps_per_second", rate(0)},
          {"speedup", t.median_ratio(0, 1)},
          {"threads", threads},
          {"threads_steps_per_second", rate(2)},
          {"thread_scaling", t.median_ratio(1, 2)},
          {"agents_steps_per_second_1", rate(3)},
          {"agents_steps_per_second_n", rate(4)},
          {"agents_thread_scaling", t.median_ratio(3, 4)},
          {"rounds", rounds}};
}

void print_bench(const nlohmann::json& j, const Task& task, Isa isa, int lanes, int threads,
                 int repeats) {
  const auto& b = j["batched"];
  const auto& s = j["single"];
  const auto& e = j["estimates"];
  fmt::print(
      "ncp bench: task {}, circuit {}, kernels {}, {}, {} unfolds; medians of {} repeats "
      "(ratios: median of ratios of timings taken in turn)\n",
      task.name, j["circuit"].get<std::string>(), to_string(isa), to_string(task.solver.precision),
      task.solver.unfolds, repeats);
  fmt::print("  machine: {}, {} hardware threads\n", j["machine"]["cpu"].get<std::string>(),
             j["machine"]["hardware_threads"].get<unsigned>());
  fmt::print("  scalar reference (ncp::Solver)  {:9.1f} ns per step\n",
             j["reference"]["ns_per_step"].get<double>());
  fmt::print("  batched, {:3d} lanes, 1 core     {:9.1f} ns per step   {:6.1f}x  ({})\n", lanes,
             b["ns_per_step"].get<double>(), b["speedup"].get<double>(),
             b["precision"].get<std::string>());
  for (Isa each : supported_isas()) {
    const auto& k = j["batched_by_isa"][std::string(to_string(each))];
    fmt::print("    {:<8}                      {:9.1f} ns per step   {:6.1f}x\n", to_string(each),
               k["ns_per_step"].get<double>(), k["speedup"].get<double>());
  }
  if (const auto& shared = j["batched_per_lane"]; !shared.is_null())
    fmt::print(
        "    a circuit per lane, {:3d} lanes {:9.1f} ns per step   {:6.1f}x  (4 agents' "
        "estimates in shared blocks)\n",
        shared["lanes"].get<int>(), shared["ns_per_step"].get<double>(),
        shared["speedup"].get<double>());
  const auto& other = j["batched_other_precision"];
  fmt::print("    {:<16}              {:9.1f} ns per step   {:6.1f}x\n",
             fmt::format("{}, {}", other["precision"].get<std::string>(), to_string(isa)),
             other["ns_per_step"].get<double>(), other["speedup"].get<double>());
  fmt::print(
      "  single rollout{}      {:9.1f} ns per step   {:6.1f}x  (timed one by one: p50 {:.0f}, "
      "p99 {:.0f}, max {:.0f} ns, incl. ~{:.0f} ns clock)\n",
      s["register_kernel"].get<bool>() ? " (registers)" : " (one lane) ",
      s["ns_per_step"].get<double>(), s["speedup"].get<double>(), s["p50_ns"].get<double>(),
      s["p99_ns"].get<double>(), s["max_ns"].get<double>(), s["clock_ns"].get<double>());
  fmt::print("  objective estimates (N = {}), environment steps per second ({} rounds):\n",
             e["rollouts"].get<int>(), e["rounds"].get<int>());
  fmt::print("    reference, 1 thread           {:9.3g}\n",
             e["reference_steps_per_second"].get<double>());
  fmt::print("    engine, 1 thread              {:9.3g}   {:6.1f}x\n",
             e["steps_per_second"].get<double>(), e["speedup"].get<double>());
  fmt::print("    engine, {} threads             {:9.3g}   {:6.2f}x the 1-thread rate\n", threads,
             e["threads_steps_per_second"].get<double>(), e["thread_scaling"].get<double>());
  fmt::print("    4 agents in parallel, {} thr.  {:9.3g}   {:6.2f}x the 1-thread rate\n", threads,
             e["agents_steps_per_second_n"].get<double>(),
             e["agents_thread_scaling"].get<double>());
}

int bench(BenchOptions o) {
  if (o.quick) {
    o.steps = 200;
    o.estimates = 1;
    o.repeats = 1;
  }
  const Isa isa = o.isa.empty() ? best_isa() : parse_isa(o.isa);
  const auto isas = supported_isas();
  if (std::find(isas.begin(), isas.end(), isa) == isas.end())
    throw Error(fmt::format("--isa {}: this CPU cannot run it", o.isa));
  const Task task = o.task.load_task();
  const Circuit circuit = o.task.load_circuit(task);
  const auto env = make_environment(task.environment);
  const auto clamped = make_interface(task, circuit, env->sizes()).clamped_neurons();
  const CompiledCircuit compiled(circuit, clamped, task.solver);
  const int lanes = o.lanes > 0 ? o.lanes : task.objective.rollouts;
  const int threads = std::max(2, static_cast<int>(tbb::global_control::active_value(
                                      tbb::global_control::max_allowed_parallelism)));

  nlohmann::json j = kernel_timings(circuit, clamped, task, compiled, isa, lanes, o);
  j["task"] = task.name;
  j["circuit"] = o.task.circuit.empty() ? task.circuit : o.task.circuit;
  j["isa"] = to_string(isa);
  j["unfolds"] = task.solver.unfolds;
  j["precision"] = to_string(task.solver.precision);
  j["machine"] = machine();
  j["estimates"] = estimate_timings(task, circuit, isa, threads, o);
  j["repeats"] = o.repeats;
  if (o.json)
    fmt::print("{}\n", j.dump());
  else
    print_bench(j, task, isa, lanes, threads, o.repeats);
  return 0;
}

}  // namespace

void add_bench_command(CLI::App& app, Action& action) {
  auto options = std::make_shared<BenchOptions>();
  auto* command = app.add_subcommand(
      "bench", "Time the fast engine against the scalar reference solver (same run)");
  options->task.task = "mountaincar-gym";
  command->add_option("task", options->task.task, "Task to time (default mountaincar-gym)");
  command->add_option("--circuit", options->task.circuit, "Circuit file or built-in name");
  command->add_option("--set", options->task.overrides, "Override a task key")
      ->type_name("KEY=VALUE");
  command->add_option("--isa", options->isa, "Kernels: scalar, avx2, avx512 (default: widest)");
  command->add_option("--lanes", options->lanes, "Batched rollouts (default: the task's N)")
      ->check(CLI::Range(1, 4096));
  command->add_option("--steps", options->steps, "Environment steps per timing")
      ->check(CLI::Range(10, 100000000));
  command->add_option("--estimates", options->estimates, "Objective estimates per timing")
      ->check(CLI::Range(1, 1000000));
  command->add_option("--repeats", options->repeats, "Repeats (the median is reported)")
      ->check(CLI::Range(1, 1000));
  command->add_flag("--quick", options->quick, "A few milliseconds of each (smoke test)");
  command->add_flag("--json", options->json, "Print one JSON object");
  command->callback([options, &action] { action = [options] { return bench(*options); }; });
}

}  // namespace ncp::cli
