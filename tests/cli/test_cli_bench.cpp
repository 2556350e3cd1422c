// `ncp bench`: the engine's measurements as JSON, and an unknown instruction set refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "test_support.hpp"

using ::testing::HasSubstr;

namespace {

TEST(EngineCli, BenchRunsAndReportsJson) {
  const auto r = ncp::test::run_cli("bench --quick --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j.at("reference").at("ns_per_step").get<double>(), 0.0);
  EXPECT_GT(j.at("batched").at("ns_per_step").get<double>(), 0.0);
  // float32 by default: four agents' estimates with a circuit per lane.
  EXPECT_EQ(j.at("batched_per_lane").at("lanes").get<int>(), 80);
  EXPECT_GT(j.at("batched_per_lane").at("ns_per_step").get<double>(), 0.0);
  EXPECT_GT(j.at("single").at("p99_ns").get<double>(), 0.0);
  EXPECT_GT(j.at("estimates").at("steps_per_second").get<double>(), 0.0);
  EXPECT_GT(j.at("estimates").at("agents_thread_scaling").get<double>(), 0.0);
  EXPECT_EQ(j.at("estimates").at("rounds").get<int>(), 1);
#if defined(__linux__) && defined(__x86_64__)  // named from /proc/cpuinfo, not the fallback
  EXPECT_THAT(j.at("machine").at("cpu").get<std::string>(), HasSubstr("model"));
#endif
  EXPECT_GE(j.at("machine").at("hardware_threads").get<unsigned>(), 1u);
}

TEST(EngineCli, BenchRejectsUnknownIsa) {
  const auto r = ncp::test::run_cli("bench --quick --isa sse9");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("sse9"));
}

}  // namespace
