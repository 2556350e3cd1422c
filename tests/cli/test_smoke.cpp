#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_support.hpp"

using ::testing::HasSubstr;

TEST(Cli, HelpListsCommands) {
  const auto r = ncp::test::run_cli("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* command : {"run", "simulate", "trace", "circuit", "tasks"})
    EXPECT_THAT(r.out, HasSubstr(command)) << command;
}
