// The CLI's usage errors are one line naming the --help to read; help itself is no error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

// CLI11 used to print the error and "Run with --help for more information." on two lines.
TEST(Messages, UsageErrorsAreOneLine) {
  for (const std::string args : {"run", "run mountaincar-gym --bogus", "frobnicate",
                                 "train parking --agents x", "circuit show"}) {
    const auto r = test::run_cli(args);
    EXPECT_NE(r.exit_code, 0) << args;
    ASSERT_FALSE(r.err.empty()) << args;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << args << ": " << r.err;
    EXPECT_TRUE(r.err.starts_with("ncp: error: ")) << r.err;
    EXPECT_THAT(r.err, HasSubstr("--help"));
  }
  EXPECT_THAT(test::run_cli("run mountaincar-gym --bogus").err, HasSubstr("see `ncp run --help`"));
  EXPECT_EQ(test::run_cli("--help").exit_code, 0);  // help is no error
}

}  // namespace
}  // namespace ncp
