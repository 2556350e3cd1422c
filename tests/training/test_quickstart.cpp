// The README's main command path (scripts/demo.sh, called by scripts/quickstart.sh after the
// build) on the default task, with a tiny budget.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>

#include "test_support.hpp"

using ::testing::HasSubstr;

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
  EXPECT_THAT(text, HasSubstr("success rate"));
  EXPECT_THAT(text, HasSubstr("parking: 1 episode (seed 1)"));
  EXPECT_THAT(text, HasSubstr("== what was learned =="));
  EXPECT_THAT(text, HasSubstr("Untrained, the circuit's mean return is -47.058"));
  // Three iterations cannot solve it, and the demo says so in plain words.
  EXPECT_THAT(text, HasSubstr("not solved yet"));
  EXPECT_THAT(text, HasSubstr("circuit parking"));
  for (const char* file : {"best.ncp", "best-episode.gif", "best-activity.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "run" / file)) << file;
    EXPECT_THAT(text, HasSubstr((dir / "run" / file).string())) << file;
  }
  // Running it again continues the same run instead of failing.
  ASSERT_EQ(std::system(command.c_str()), 0);
}
