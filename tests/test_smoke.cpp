#include <gtest/gtest.h>

#include "test_support.hpp"

TEST(Cli, HelpListsCommands) {
  const auto r = ncp::test::run_cli("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* command : {"run", "simulate", "trace", "circuit", "tasks"})
    EXPECT_NE(r.out.find(command), std::string::npos) << command;
}
