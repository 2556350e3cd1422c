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
  EXPECT_NE(text.find("parking: 1 episodes"), std::string::npos) << text;
  EXPECT_NE(text.find("== what was learned =="), std::string::npos) << text;
  EXPECT_NE(text.find("Untrained, the circuit's mean return is -47.058"), std::string::npos)
      << text;
  // Three iterations cannot solve it, and the demo says so in plain words.
  EXPECT_NE(text.find("not solved yet"), std::string::npos) << text;
  EXPECT_NE(text.find("circuit parking"), std::string::npos) << text;
  for (const char* file : {"best.ncp", "best-episode.gif", "best-activity.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "run" / file)) << file;
    EXPECT_NE(text.find((dir / "run" / file).string()), std::string::npos) << file;
  }
  // Running it again continues the same run instead of failing.
  ASSERT_EQ(std::system(command.c_str()), 0);
}
