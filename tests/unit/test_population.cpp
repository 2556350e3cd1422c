// Populations of parameter vectors (ncp/population.hpp): every estimate is the one the
// Evaluator gives the candidate alone, whatever the number of threads; bad rows and files
// are refused with their row and column.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "ncp/circuit_io.hpp"
#include "ncp/engine.hpp"
#include "ncp/error.hpp"
#include "ncp/population.hpp"
#include "ncp/random.hpp"
#include "ncp/rollout.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

// Short pendulum episodes: the untrained circuit drops the pole at times that differ by
// candidate and seed, so the estimates differ too.
Task pendulum_task() {
  return load_task(
      "invpend-roboschool",
      std::vector<std::string>{"horizon=150", "objective.rollouts=6", "objective.filter=3"});
}

// `rows` perturbations of the circuit's parameters, clipped to their bounds.
ParameterTable perturbed(const Circuit& circuit, std::size_t rows, std::uint64_t seed) {
  const auto layout = circuit.parameter_layout();
  const auto base = circuit.parameters();
  Random random(seed);
  ParameterTable table{rows, base.size(), {}};
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < base.size(); ++c) {
      const auto& b = layout[c].bounds;
      const double v = base[c] + 0.2 * (b.upper - b.lower) * (random.uniform() - 0.5);
      table.values.push_back(std::clamp(v, b.lower, b.upper));
    }
  return table;
}

double alone(const Task& task, const Circuit& structure, std::span<const double> theta,
             std::uint64_t seed, int episodes) {
  Circuit candidate = structure;
  candidate.set_parameters(theta);
  const Evaluator evaluator(task, candidate);
  const auto results = evaluator.episodes(episode_seeds(seed, episodes));
  return mean_of_worst(training_returns(results), task.objective.filter);
}

TEST(Population, EveryEstimateIsTheCandidatesOwn) {
  const Task task = pendulum_task();
  const Circuit tw = load_circuit("tw");
  const auto thetas = perturbed(tw, 5, 11);
  PopulationOptions options;
  options.seed = 7;
  const auto objectives = evaluate_population(task, tw, thetas, options);
  ASSERT_EQ(objectives.size(), 5u);
  for (std::size_t r = 0; r < thetas.rows; ++r)
    EXPECT_EQ(objectives[r], alone(task, tw, thetas.row(r), population_seed(7, r), 6)) << r;
  EXPECT_NE(*std::min_element(objectives.begin(), objectives.end()),
            *std::max_element(objectives.begin(), objectives.end()));
  // Common seeds: every candidate on the episodes of `ncp run --seed 7`.
  options.common_seeds = true;
  options.episodes = 4;
  const auto common = evaluate_population(task, tw, thetas, options);
  for (std::size_t r = 0; r < thetas.rows; ++r)
    EXPECT_EQ(common[r], alone(task, tw, thetas.row(r), 7, 4)) << r;
}

TEST(Population, EstimatesDoNotDependOnTheThreads) {
  const Task task = pendulum_task();
  const Circuit tw = load_circuit("tw");
  const auto thetas = perturbed(tw, 7, 3);
  PopulationOptions options;
  options.seed = 5;
  const auto all = evaluate_population(task, tw, thetas, options);
  for (const std::size_t threads : {1, 2, 3}) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    EXPECT_EQ(evaluate_population(task, tw, thetas, options), all) << threads;
  }
  EXPECT_TRUE(evaluate_population(task, tw, ParameterTable{0, thetas.columns, {}}).empty());
}

TEST(Population, ATaskProjectionAddsItsEntries) {
  const Task task = load_task(
      "halfcheetah",
      std::vector<std::string>{"horizon=10", "objective.rollouts=2", "objective.filter=1"});
  const Circuit tw = load_circuit("tw");
  const Circuit structure = population_circuit(task, tw);
  EXPECT_EQ(structure.parameter_count(), tw.parameter_count() + 17 * 2 + 2 * 6);
  ParameterTable thetas{2, structure.parameter_count(), {}};
  for (int r = 0; r < 2; ++r) {
    auto theta = structure.parameters();
    std::fill(theta.end() - 12, theta.end(), 0.5 * r);  // the output projection's entries
    thetas.values.insert(thetas.values.end(), theta.begin(), theta.end());
  }
  const auto objectives = evaluate_population(task, tw, thetas);
  EXPECT_EQ(objectives[1], alone(task, structure, thetas.row(1), population_seed(0, 1), 2));
  EXPECT_THAT(
      test::error_of([&] {
        evaluate_population(task, tw, ParameterTable{1, tw.parameter_count(), tw.parameters()});
      }),
      HasSubstr(fmt::format("{} columns, but the circuit has {} parameters", tw.parameter_count(),
                            structure.parameter_count())));
}

TEST(Population, BadRowsAreNamedByRowAndColumn) {
  const Task task = pendulum_task();
  const Circuit tw = load_circuit("tw");
  auto thetas = perturbed(tw, 3, 1);
  const auto evaluate = [&] { evaluate_population(task, tw, thetas); };
  const std::size_t cm = thetas.columns - 1;  // the last neuron's cm
  thetas.values[thetas.columns + cm] = std::nan("");
  EXPECT_THAT(test::error_of(evaluate),
              HasSubstr(fmt::format("population: row 1, column {} (cm of neuron {}) is nan, not a "
                                    "finite number",
                                    cm, tw.neurons().back().name)));
  thetas.values[thetas.columns + cm] = 0.5;
  thetas.values[2 * thetas.columns] = 7.5;  // the first synapse's weight, bounds [0, 3]
  const auto& s = tw.synapses().front();
  EXPECT_THAT(test::error_of(evaluate),
              HasSubstr(fmt::format("row 2, column 0 (w of synapse {} -> {}) is 7.5, outside its "
                                    "bounds [0, 3]",
                                    tw.neurons()[s.source].name, tw.neurons()[s.target].name)));
  thetas.values[2 * thetas.columns] = 1.0;
  PopulationOptions options;
  options.episodes = -1;
  EXPECT_THAT(test::error_of([&] { evaluate_population(task, tw, thetas, options); }),
              HasSubstr("episodes must be between 1 and"));
}

// A .npy file as numpy.save writes it (format 1.0 or 2.0, header padded to 64 bytes).
std::string npy(const std::string& descr, const std::string& shape, const std::vector<double>& v,
                bool fortran = false, int version = 1) {
  std::string header = fmt::format("{{'descr': '{}', 'fortran_order': {}, 'shape': {}, }}", descr,
                                   fortran ? "True" : "False", shape);
  const std::size_t prefix = version == 1 ? 10 : 12;
  while ((prefix + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string bytes = "\x93NUMPY";
  bytes += static_cast<char>(version);
  bytes += '\0';
  for (std::size_t i = 0; i < prefix - 8; ++i) bytes += static_cast<char>(header.size() >> (8 * i));
  bytes += header;
  const std::size_t at = bytes.size();
  bytes.resize(at + v.size() * sizeof(double));
  if (!v.empty()) std::memcpy(bytes.data() + at, v.data(), v.size() * sizeof(double));
  return bytes;
}

TEST(PopulationFile, ReadsNumpyArrays) {
  const std::vector<double> v{1, 2, 3, 4.5, -5, 6};
  for (const int version : {1, 2}) {
    const auto table = parse_npy(npy("<f8", "(2, 3)", v, false, version), "p.npy");
    EXPECT_EQ(table.rows, 2u);
    EXPECT_EQ(table.columns, 3u);
    EXPECT_EQ(table.values, v);
  }
  struct Case {
    std::string bytes, expected;
  } cases[] = {
      {npy("<f4", "(2, 3)", v), "p.npy: the array's dtype is '<f4', not '<f8'"},
      {npy(">f8", "(2, 3)", v), "the array's dtype is '>f8'"},
      {npy("<f8", "(2, 3)", v, true), "the array is in Fortran order"},
      {npy("<f8", "(6,)", v), "the array is 1-D, not 2-D"},
      {npy("<f8", "(1, 2, 3)", v), "the array is 3-D, not 2-D"},
      {npy("<f8", "(2, 4)", v), "48 bytes of data for a 2 x 4 float64 array (64 expected)"},
      {"PK\x03\x04 not numpy", "p.npy: not a .npy file"},
      {npy("<f8", "(2, 3)", v).substr(0, 20), "truncated .npy header"},
  };
  for (const auto& c : cases)
    EXPECT_THAT(test::error_of([&] { parse_npy(c.bytes, "p.npy"); }), HasSubstr(c.expected))
        << c.expected;
}

TEST(PopulationFile, ReadsCsvAndNamesTheLine) {
  const auto table = parse_population_csv("w0,w1\n\n1,2\n3, 4.5\n", "p.csv");
  EXPECT_EQ(table.rows, 2u);
  EXPECT_EQ(table.values, (std::vector<double>{1, 2, 3, 4.5}));
  struct Case {
    std::string text, expected;
  } cases[] = {
      {"1,2\n3\n", "p.csv:2: 1 values, the rows above have 2"},
      {"1,nan\n", "p.csv:1: column 1 ('nan') is not a finite number"},
      {"1,2\n3,x\n", "p.csv:2: not a row of numbers: '3,x'"},
      {"1,1e999\n", "column 1 ('1e999') is out of a double's range"},
  };
  for (const auto& c : cases)
    EXPECT_THAT(test::error_of([&] { parse_population_csv(c.text, "p.csv"); }),
                HasSubstr(c.expected))
        << c.expected;
  test::TempDir dir;
  test::write_file(dir / "empty.csv", "w0,w1\n");
  EXPECT_THAT(test::error_of([&] { read_population_file(dir / "empty.csv"); }),
              HasSubstr("no parameter vectors"));
  test::write_file(dir / "p.npy", npy("<f8", "(1, 2)", {1, 2}));
  EXPECT_EQ(read_population_file(dir / "p.npy").values, (std::vector<double>{1, 2}));
}

}  // namespace
}  // namespace ncp
