// Task files: the built-in preset, overrides, and errors naming the file and key.
#include <gtest/gtest.h>

#include <functional>

#include "ncp/error.hpp"
#include "ncp/task.hpp"
#include "test_support.hpp"

namespace ncp {
namespace {

using test::error_of;

TEST(Task, MountainCarPresetHasThePapersSettings) {
  const Task t = load_task("mountaincar-gym");
  EXPECT_EQ(t.environment, "MountainCarContinuous-v0");
  EXPECT_EQ(t.horizon, 1000);
  EXPECT_EQ(t.objective.rollouts, 20);
  EXPECT_EQ(t.objective.filter, 20);
  EXPECT_EQ(t.search.iterations, 50000);
  EXPECT_EQ(t.search.schedule[0].start, 6);
  EXPECT_FALSE(t.mapping.saturate);
  EXPECT_EQ(t.mapping.motor_v_lo, -60);
  EXPECT_TRUE(t.warmup_step);
  ASSERT_EQ(t.sensory.size(), 2u);
  EXPECT_EQ(t.sensory[0].positive, "PLM");
  EXPECT_EQ(t.sensory[1].upper, 0.02);
  EXPECT_EQ(t.sensory[1].lower, -0.02);
  EXPECT_EQ(t.success.threshold, 90);
}

TEST(Task, OverridesChangeKeysBeforeValidation) {
  const std::vector<std::string> set{"model.sensory_saturation=true", "sensory[1].bound=0.3",
                                     "objective.filter=5", "search.w.start=4"};
  const Task t = load_task("mountaincar-gym", set);
  EXPECT_TRUE(t.mapping.saturate);
  EXPECT_EQ(t.sensory[1].upper, 0.3);
  EXPECT_EQ(t.objective.filter, 5);
  EXPECT_EQ(t.search.schedule[0].start, 4);
  const std::vector<std::string> bad{"objective.filter=50"};
  EXPECT_NE(error_of([&] { load_task("mountaincar-gym", bad); }).find("cannot exceed"),
            std::string::npos);
  const std::vector<std::string> malformed{"objective.filter"};
  EXPECT_NE(error_of([&] { load_task("mountaincar-gym", malformed); }).find("expected KEY=VALUE"),
            std::string::npos);
}

TEST(Task, ErrorsNameTheFileAndKey) {
  const std::string good = builtin_task_text("mountaincar-gym");
  ASSERT_FALSE(good.empty());
  struct Case {
    std::string text;
    std::string expected;
  } cases[] = {
      {"bogus = 1\n" + good, "t.toml:1: unknown key 'bogus'"},
      {good + "\nbogus = 1\n", "unknown key 'success.bogus'"},
      {good + "\n[objective.extra]\nx = 1\n", "unknown key 'objective.extra'"},
      {"name = 'x'\n", "missing key 'environment'"},
      {good.substr(0, good.find("[objective]")) + "[objective]\nrollouts = 20\n[success]\nthreshold=1\n",
       "missing key 'objective.filter'"},
      {"name = 'x'\nenvironment = [\n", "t.toml:2:"},
  };
  for (const auto& c : cases) {
    const auto message = error_of([&] { parse_task(c.text, "t.toml"); });
    EXPECT_NE(message.find(c.expected), std::string::npos) << "got: " << message;
  }
  const auto unknown = error_of([] { load_task("no-such-task"); });
  EXPECT_NE(unknown.find("no-such-task: no such task file or built-in task (built-ins: "),
            std::string::npos) << unknown;
  EXPECT_NE(unknown.find("mountaincar-gym"), std::string::npos) << unknown;
}

TEST(Task, InterfaceResolvesNeuronNames) {
  const Task t = load_task("mountaincar-gym");
  Circuit c;
  Neuron n;
  n.name = "ONLY";
  c.add_neuron(n);
  const auto env = make_environment(t.environment);
  EXPECT_NE(error_of([&] { make_interface(t, c, *env); }).find("has no neuron 'PLM'"),
            std::string::npos);
}

}  // namespace
}  // namespace ncp
