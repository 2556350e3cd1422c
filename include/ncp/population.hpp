#pragma once
// Objective estimates of many parameter vectors of one circuit at once, for optimisers that
// propose a population and want its scores back (CMA-ES, OpenAI-ES: ask and tell). Python's
// ncp.evaluate_population and `ncp evaluate --population` both call evaluate_population().
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/environment.hpp"
#include "ncp/task.hpp"

namespace ncp {

// Parameter vectors, one per row, row-major: row r is values[r * columns, (r + 1) * columns).
struct ParameterTable {
  std::size_t rows = 0;
  std::size_t columns = 0;
  std::vector<double> values;
  std::span<const double> row(std::size_t r) const {
    return std::span<const double>(values).subspan(r * columns, columns);
  }
};

struct PopulationOptions {
  int episodes = 0;  // per candidate; 0: the task's objective.rollouts
  std::uint64_t seed = 0;
  // Every candidate on the same episodes (episode_seeds(seed, episodes)), as the trainer's
  // search.common_seeds: differences between candidates are then not differences of luck.
  bool common_seeds = false;
  EnvironmentFactory environment;  // replaces the task's named environment
};

// The circuit whose parameter vectors a population holds: `circuit`, with a zero projection
// of the task's shape when the task maps through one and the circuit has none (the trainer
// searches the same vector). Its parameter_layout() says what each column is.
Circuit population_circuit(const Task& task, const Circuit& circuit,
                           const EnvironmentFactory& environment = {});

// The seed of candidate `index`'s episodes: it runs episode_seeds(population_seed(seed,
// index), N), so `ncp run --seed S` with S = population_seed(seed, index) (or ncp.evaluate)
// repeats them.
std::uint64_t population_seed(std::uint64_t seed, std::size_t index);

// Throws ncp::Error naming `source`, the row and the column of the first entry that is not
// finite or lies outside its parameter's bounds, or when the columns are not the circuit's
// parameter count.
void check_population(const ParameterTable& thetas, const Circuit& circuit,
                      std::string_view source);

// The objective estimate of every row, as the trainer's: the mean of the worst k of the
// candidate's N training returns (k the task's objective.filter, at most N). Candidates run in
// parallel over the available threads, each as one batch of the engine; the estimates depend
// on the seed and the rows only, not on the threads. `circuit` is the structure the rows fill
// in (population_circuit() is applied); throws as check_population() for a bad row.
std::vector<double> evaluate_population(const Task& task, const Circuit& circuit,
                                        const ParameterTable& thetas,
                                        const PopulationOptions& options = {});

// A population file: `.npy` (a 2-D little-endian float64 array in C order, as numpy.save
// writes np.float64 arrays) or else CSV (rows of numbers, an optional first row of column
// names). Throws ncp::Error naming the file for anything else.
ParameterTable read_population_file(const std::filesystem::path& path);
ParameterTable parse_npy(std::string_view bytes, std::string_view source);
ParameterTable parse_population_csv(std::string_view text, std::string_view source);

}  // namespace ncp
