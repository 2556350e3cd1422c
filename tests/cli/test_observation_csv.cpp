// ncp simulate --observations: a header is a first row of names; nan and inf are errors
// naming their line, never a silently dropped row.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

test::CommandResult simulate(const test::TempDir& dir, const std::string& csv) {
  test::write_file(dir / "obs.csv", csv);
  return test::run_cli("simulate mountaincar-gym --observations " + (dir / "obs.csv").string() +
                       " --out " + (dir / "out.csv").string());
}

TEST(ObservationCsv, NanOrInfOnTheFirstLineIsAnErrorNotAHeader) {
  test::TempDir dir;
  const auto nan = simulate(dir, "0.1,nan\n0.2,0.3\n");
  EXPECT_NE(nan.exit_code, 0);
  EXPECT_THAT(nan.err, HasSubstr("obs.csv:1: column 1 ('nan') is not a finite number"));
  const auto inf = simulate(dir, "-inf,0.1\n0.2,0.3\n");
  EXPECT_NE(inf.exit_code, 0);
  EXPECT_THAT(inf.err, HasSubstr("obs.csv:1: column 0 ('-inf') is not a finite number"));
}

TEST(ObservationCsv, NanOrInfInALaterRowNamesItsLine) {
  test::TempDir dir;
  const auto r = simulate(dir, "position,velocity\n0.1,0.2\n0.3,INF\n");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("obs.csv:3: column 1 ('INF') is not a finite number"));
  const auto huge = simulate(dir, "position,velocity\n0.1,1e999\n");
  EXPECT_NE(huge.exit_code, 0);
  EXPECT_THAT(huge.err, HasSubstr("obs.csv:2: column 1 ('1e999') is out of a double's range"));
}

TEST(ObservationCsv, AFirstRowMixingNumbersAndNamesIsAnError) {
  test::TempDir dir;
  const auto r = simulate(dir, "0.1,velocity\n0.2,0.3\n");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("obs.csv:1: not a row of numbers"));
}

TEST(ObservationCsv, AHeaderOfNamesIsSkippedAndNumericFirstRowsAreData) {
  test::TempDir dir;
  const auto header = simulate(dir, "position,velocity\n0.1,0.2\n0.3,0.01\n");
  ASSERT_EQ(header.exit_code, 0) << header.err;
  const auto with_header =
      test::run_cli("simulate mountaincar-gym --observations " + (dir / "obs.csv").string());
  const auto data = simulate(dir, "0.1,0.2\n0.3,0.01\n");
  ASSERT_EQ(data.exit_code, 0) << data.err;
  const auto without_header =
      test::run_cli("simulate mountaincar-gym --observations " + (dir / "obs.csv").string());
  EXPECT_EQ(with_header.out, without_header.out);
  EXPECT_EQ(std::count(without_header.out.begin(), without_header.out.end(), '\n'), 3);
}

}  // namespace
}  // namespace ncp
