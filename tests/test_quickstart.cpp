// The README's main command path (scripts/demo.sh, called by scripts/quickstart.sh after the
// build) on the default task, with a tiny budget.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>

#include "test_support.hpp"

TEST(Quickstart, DemoTrainsAndShowsTheResult) {
  ncp::test::TempDir dir;
  const auto log = dir / "log";
  const std::string command = "NCP_DEMO_ITERATIONS=3 NCP_DEMO_AGENTS=2 " +
                              (ncp::test::source_dir() / "scripts/demo.sh").string() + " " +
                              NCP_CLI + " " + (dir / "run").string() + " >" + log.string() +
                              " 2>&1 </dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("success rate"), std::string::npos) << text;
  EXPECT_NE(text.find("100 episodes"), std::string::npos) << text;
  EXPECT_NE(text.find("circuit tw"), std::string::npos) << text;
  EXPECT_TRUE(std::filesystem::exists(dir / "run" / "best.ncp"));
  // Running it again continues the same run instead of failing.
  ASSERT_EQ(std::system(command.c_str()), 0);
}
