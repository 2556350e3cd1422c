// Microbenchmarks of the engine (Google Benchmark). `ncp bench` gives the summary figures;
// these break them down per kernel set and batch width. Rates (items_per_second) are per
// CPU second, so time taken by other processes on a shared machine does not count.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/engine.hpp"
#include "ncp/generate.hpp"
#include "ncp/random.hpp"
#include "ncp/rollout.hpp"
#include "ncp/solver.hpp"
#include "ncp/task.hpp"

namespace {

const std::vector<int> kTwSensory{0, 1, 6, 7};  // PVD, PLM, AVM, ALM

const ncp::Circuit& tw() {
  static const ncp::Circuit circuit = ncp::load_circuit("tw");
  return circuit;
}

// Input potentials that change every step, as an environment's would.
std::vector<double> input_walk(std::size_t count) {
  ncp::Random random(1);
  std::vector<double> v(count);
  for (double& x : v) x = -70.0 + 60.0 * random.uniform();
  return v;
}

constexpr std::size_t kInputSteps = 256;

// With --benchmark_repetitions: the fastest repetition, i.e. the one least disturbed by other
// processes on a shared machine (the median is reported too).
double min_of(const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
}

void reference_solver(benchmark::State& state) {
  const ncp::Solver solver(tw(), kTwSensory);
  std::vector<double> v(11), scratch(11);
  const auto in = input_walk(4 * kInputSteps);
  solver.reset(v);
  std::size_t t = 0;
  for (auto _ : state) {
    solver.advance(v, std::span(in).subspan(4 * (t++ % kInputSteps), 4), scratch);
    benchmark::DoNotOptimize(v.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(reference_solver)->ComputeStatistics("min", min_of);

// The TW circuit with parameters drawn within their bounds (seed `seed`): another agent's.
ncp::Circuit redrawn_tw(std::uint64_t seed) {
  return ncp::with_parameters_drawn(tw(), seed);
}

// Items = environment steps of one rollout (lanes x batch steps). With per_lane, float32,
// each lane has its own circuit (another agent's).
void run_batched(benchmark::State& state, ncp::LaneCircuits lane_circuits) {
  const auto isa = static_cast<ncp::Isa>(state.range(0));
  const int lanes = static_cast<int>(state.range(1));
  const auto isas = ncp::supported_isas();
  if (std::find(isas.begin(), isas.end(), isa) == isas.end()) {
    state.SkipWithError("the CPU lacks this instruction set");
    return;
  }
  const ncp::CompiledCircuit compiled(tw(), kTwSensory);
  ncp::BatchSolver batch(compiled, lanes, isa, lane_circuits);
  if (lane_circuits == ncp::LaneCircuits::per_lane)
    for (int lane = 0; lane < lanes; ++lane)
      batch.set_circuit(
          lane, ncp::CompiledCircuit(redrawn_tw(static_cast<std::uint64_t>(lane)), kTwSensory));
  const auto in = input_walk(4 * kInputSteps);
  std::size_t t = 0;
  for (auto _ : state) {
    const auto values = std::span(in).subspan(4 * (t++ % kInputSteps), 4);
    for (int lane = 0; lane < lanes; ++lane) batch.set_inputs(lane, values);
    batch.advance(lanes);
    benchmark::DoNotOptimize(batch.potential(0, 9));
  }
  state.SetItemsProcessed(state.iterations() * lanes);
  state.SetLabel(std::string(ncp::to_string(isa)));
}

void batched(benchmark::State& state) {
  run_batched(state, ncp::LaneCircuits::shared);
}
BENCHMARK(batched)->ArgsProduct({{0, 1, 2}, {1, 8, 20, 24, 64}})->ComputeStatistics("min", min_of);

void batched_per_lane(benchmark::State& state) {
  run_batched(state, ncp::LaneCircuits::per_lane);
}
BENCHMARK(batched_per_lane)
    ->ArgsProduct({{0, 1, 2}, {20, 32, 40, 80, 120}})
    ->ComputeStatistics("min", min_of);

void run_single(benchmark::State& state, ncp::Precision precision) {
  const auto isa = static_cast<ncp::Isa>(state.range(0));
  const auto isas = ncp::supported_isas();
  if (std::find(isas.begin(), isas.end(), isa) == isas.end()) {
    state.SkipWithError("the CPU lacks this instruction set");
    return;
  }
  ncp::SolverOptions options;
  options.precision = precision;
  ncp::RealtimeSolver solver(ncp::CompiledCircuit(tw(), kTwSensory, options), isa);
  const auto in = input_walk(4 * kInputSteps);
  std::size_t t = 0;
  for (auto _ : state) {
    solver.advance(std::span(in).subspan(4 * (t++ % kInputSteps), 4));
    benchmark::DoNotOptimize(solver.potentials().data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(std::string(ncp::to_string(isa)) +
                 (solver.uses_register_kernel() ? " registers" : " one lane"));
}
void single(benchmark::State& state) {
  run_single(state, ncp::Precision::float32);
}
BENCHMARK(single)->DenseRange(0, 2)->ComputeStatistics("min", min_of);

void single_float64(benchmark::State& state) {
  run_single(state, ncp::Precision::float64);
}
BENCHMARK(single_float64)->DenseRange(0, 2)->ComputeStatistics("min", min_of);

// One objective estimate (N = 20 rollouts of mountaincar-gym, environment included) on one
// thread. Items = environment steps.
void estimate(benchmark::State& state) {
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const auto task = ncp::load_task("mountaincar-gym");
  const ncp::Evaluator evaluator(task, tw());
  const auto isa = ncp::best_isa();
  std::uint64_t seed = 0;
  long steps = 0;
  for (auto _ : state)
    for (const auto& r : evaluator.episodes(ncp::episode_seeds(seed++, 20), isa)) steps += r.steps;
  state.SetItemsProcessed(steps);
}
BENCHMARK(estimate)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);

// The estimates of `agents` agents (20 rollouts of mountaincar-gym each, each agent its own
// circuit) in one episodes_together() call on one thread. Items = environment steps.
void estimates_together(benchmark::State& state) {
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const auto task = ncp::load_task("mountaincar-gym");
  const auto agents = static_cast<std::size_t>(state.range(0));
  std::vector<std::unique_ptr<ncp::Evaluator>> evaluators;
  for (std::size_t a = 0; a < agents; ++a)
    evaluators.push_back(std::make_unique<ncp::Evaluator>(task, redrawn_tw(a)));
  const auto isa = ncp::best_isa();
  std::uint64_t seed = 0;
  long steps = 0;
  for (auto _ : state) {
    std::vector<std::vector<std::uint64_t>> seeds;
    for (std::size_t a = 0; a < agents; ++a) seeds.push_back(ncp::episode_seeds(seed++, 20));
    std::vector<ncp::EpisodeRequest> requests;
    for (std::size_t a = 0; a < agents; ++a) requests.push_back({evaluators[a].get(), seeds[a]});
    for (const auto& results : ncp::episodes_together(requests, isa, 1))
      for (const auto& r : results) steps += r.steps;
  }
  state.SetItemsProcessed(steps);
}
BENCHMARK(estimates_together)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Arg(6)
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", min_of);

}  // namespace

BENCHMARK_MAIN();
