// `ncp evaluate TASK --population FILE` through the real binary: CSV and .npy give the same
// scores, the library's, whatever the threads; bad files are refused with one line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "ncp/circuit_io.hpp"
#include "ncp/population.hpp"
#include "ncp/task.hpp"
#include "test_support.hpp"
#include "util/text.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

const std::vector<std::string> kSettings{"horizon=100", "objective.rollouts=4",
                                         "objective.filter=2"};
const std::string kTask =
    "invpend-roboschool --set horizon=100 --set objective.rollouts=4 "
    "--set objective.filter=2";

// Three candidates: the TW circuit as it is and with two of its weights changed.
ParameterTable population() {
  const auto theta = load_circuit("tw").parameters();
  ParameterTable table{3, theta.size(), {}};
  for (int r = 0; r < 3; ++r) {
    auto row = theta;
    row[0] = 0.5 * r;
    row[2] = 2.5 - 0.5 * r;
    table.values.insert(table.values.end(), row.begin(), row.end());
  }
  return table;
}

std::string csv(const ParameterTable& table) {
  std::string text;
  for (std::size_t c = 0; c < table.columns; ++c) text += fmt::format("{}p{}", c ? "," : "", c);
  text += '\n';
  for (std::size_t r = 0; r < table.rows; ++r) {
    const auto row = table.row(r);
    for (std::size_t c = 0; c < row.size(); ++c) text += fmt::format("{}{}", c ? "," : "", row[c]);
    text += '\n';
  }
  return text;
}

// numpy.save's format 1.0 for a 2-D array of `descr`.
std::string npy(const ParameterTable& table, const std::string& descr = "<f8") {
  std::string header = fmt::format("{{'descr': '{}', 'fortran_order': False, 'shape': ({}, {}), }}",
                                   descr, table.rows, table.columns);
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string bytes = "\x93NUMPY\x01";
  bytes += '\0';
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  bytes += header;
  const std::size_t at = bytes.size();
  bytes.resize(at + table.values.size() * sizeof(double));
  std::memcpy(bytes.data() + at, table.values.data(), table.values.size() * sizeof(double));
  return bytes;
}

// The objectives of `candidate,objective` rows.
std::vector<double> objectives(const std::string& out) {
  std::vector<double> values;
  const auto lines = detail::split_lines(out);
  if (lines.empty()) {
    ADD_FAILURE() << "no output";
    return values;
  }
  EXPECT_EQ(lines[0], "candidate,objective");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto fields = detail::split(lines[i], ',');
    EXPECT_EQ(fields.size(), 2u) << lines[i];
    EXPECT_EQ(fields[0], std::to_string(i - 1));
    values.push_back(detail::parse_double(fields.back()).value_or(-1e300));
  }
  return values;
}

TEST(CliEvaluate, CsvAndNpyGiveTheLibrarysScoresWhateverTheThreads) {
  test::TempDir dir;
  const auto thetas = population();
  test::write_file(dir / "p.csv", csv(thetas));
  test::write_file(dir / "p.npy", npy(thetas));
  const auto from_csv = test::run_cli("evaluate " + kTask + " --population " +
                                      (dir / "p.csv").string() + " --seed 3 --threads 1");
  ASSERT_EQ(from_csv.exit_code, 0) << from_csv.err;
  const auto from_npy = test::run_cli("evaluate " + kTask + " --population " +
                                      (dir / "p.npy").string() + " --seed 3 --threads 2");
  ASSERT_EQ(from_npy.exit_code, 0) << from_npy.err;
  EXPECT_EQ(from_csv.out, from_npy.out);
  PopulationOptions options;
  options.seed = 3;
  const auto expected = evaluate_population(load_task("invpend-roboschool", kSettings),
                                            load_circuit("tw"), thetas, options);
  EXPECT_EQ(objectives(from_csv.out), expected);
  EXPECT_NE(expected[0], expected[2]);

  const auto to_file =
      test::run_cli("evaluate " + kTask + " --population " + (dir / "p.npy").string() +
                    " --seed 3 --out " + (dir / "scores.csv").string());
  ASSERT_EQ(to_file.exit_code, 0) << to_file.err;
  EXPECT_EQ(test::slurp(dir / "scores.csv"), from_csv.out);
  EXPECT_THAT(to_file.out, HasSubstr("invpend-roboschool: 3 candidates x 4 episodes (seed 3)"));
}

TEST(CliEvaluate, BadPopulationsGiveOneLineAndNonzeroExit) {
  test::TempDir dir;
  auto thetas = population();
  const auto columns = thetas.columns;
  test::write_file(dir / "f4.npy", npy(thetas, "<f4"));
  thetas.values[columns] = 9.0;  // row 1's first weight, bounds [0, 3]
  test::write_file(dir / "outside.npy", npy(thetas));
  test::write_file(dir / "short.csv", "1,2,3\n");
  test::write_file(dir / "nan.csv", "p0\nnan\n");
  test::write_file(dir / "empty.csv", "");
  const std::string cheetah = "halfcheetah --set horizon=5";
  struct Case {
    std::string args, expected;
  } cases[] = {
      {"evaluate " + kTask, "--population is required"},
      {"evaluate " + kTask + " --population /nonexistent.npy", "--population"},
      {"evaluate " + kTask + " --population " + (dir / "f4.npy").string(),
       "f4.npy: the array's dtype is '<f4', not '<f8'"},
      {"evaluate " + kTask + " --population " + (dir / "outside.npy").string(),
       "outside.npy: row 1, column 0 (w of synapse"},
      {"evaluate " + kTask + " --population " + (dir / "short.csv").string(),
       fmt::format("short.csv: 3 columns, but the circuit has {} parameters", columns)},
      {"evaluate " + cheetah + " --population " + (dir / "short.csv").string(),
       fmt::format("the circuit has {} parameters", columns + 17 * 2 + 2 * 6)},
      {"evaluate " + kTask + " --population " + (dir / "nan.csv").string(),
       "nan.csv:2: column 0 ('nan') is not a finite number"},
      {"evaluate " + kTask + " --population " + (dir / "empty.csv").string(),
       "empty.csv: no parameter vectors"},
      {"evaluate " + kTask + " --population " + (dir / "short.csv").string() + " --episodes 0",
       "--episodes"},
  };
  for (const auto& c : cases) {
    const auto r = test::run_cli(c.args);
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.expected)) << c.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

}  // namespace
}  // namespace ncp
