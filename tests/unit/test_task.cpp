// Task files: the built-in preset, overrides, and errors naming the file and key.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/rollout.hpp"
#include "ncp/task.hpp"
#include "search/run_identity.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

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

// search.md: the mountain-car script's own schedule (start, floor, cap, std range per kind;
// the weight count goes back to 12 past 16), not the pendulum's.
TEST(Task, MountainCarHasItsScriptsPerturbationSchedule) {
  const Task t = load_task("mountaincar-gym");
  struct Expected {
    ParameterKind kind;
    double std_low, std_high;
    int start, floor, cap, over_cap;
  } expected[] = {{ParameterKind::weight, 0.01, 0.8, 6, 6, 16, 12},
                  {ParameterKind::sigma, 0.01, 0.08, 5, 5, 12, -1},
                  {ParameterKind::vleak, 0.1, 3.0, 5, 4, 8, -1},
                  {ParameterKind::gleak, 0.05, 0.8, 4, 4, 8, -1},
                  {ParameterKind::cm, 0.01, 0.3, 4, 4, 7, -1}};
  for (const auto& e : expected) {
    const auto& s = t.search.schedule[static_cast<int>(e.kind)];
    SCOPED_TRACE(std::string(to_string(e.kind)));
    EXPECT_EQ(s.std_low, e.std_low);
    EXPECT_EQ(s.std_high, e.std_high);
    EXPECT_EQ(s.start, e.start);
    EXPECT_EQ(s.floor, e.floor);
    EXPECT_EQ(s.cap, e.cap);
    EXPECT_EQ(s.over_cap, e.over_cap);
  }
  // Every other task keeps the pendulum's schedule (search.md).
  const Task pendulum = load_task("invpend-roboschool");
  const SearchSettings defaults;
  for (int k = 0; k < kScheduledKinds; ++k) {
    EXPECT_EQ(pendulum.search.schedule[k].start, defaults.schedule[k].start) << k;
    EXPECT_EQ(pendulum.search.schedule[k].cap, defaults.schedule[k].cap) << k;
    EXPECT_EQ(pendulum.search.schedule[k].std_high, defaults.schedule[k].std_high) << k;
  }
  ASSERT_EQ(t.success.traps.size(), 1u);
  EXPECT_NE(find_trap(t.success, -0.0004), nullptr);
  EXPECT_EQ(find_trap(t.success, 97.0), nullptr);
}

TEST(Task, SearchMethodIsReadAndChecked) {
  EXPECT_EQ(load_task("parking").search.method, SearchMethod::restarts);  // the default
  const std::vector<std::string> paper{"search.method=paper"};
  EXPECT_EQ(load_task("parking", paper).search.method, SearchMethod::paper);
  EXPECT_FALSE(load_task("parking").search.reevaluate);  // deterministic: the original skips it
  EXPECT_TRUE(load_task("mountaincar-gym").search.reevaluate);
  const std::vector<std::string> bad{"search.method=annealing"};
  EXPECT_THAT(error_of([&] { load_task("parking", bad); }), HasSubstr("search.method' must be"));
  const std::vector<std::string> over{"search.w.over_cap=20"};
  EXPECT_THAT(error_of([&] { load_task("mountaincar-gym", over); }), HasSubstr("[search.w]"));
}

TEST(Task, SymmetryBreakingCanBeSwitchedOffForAShapedStart) {
  const SearchSettings defaults;
  const Task on = load_task("mountaincar-rllab");
  for (int k = 0; k < kScheduledKinds; ++k)
    EXPECT_EQ(on.search.symmetry_breaking[k].count, defaults.symmetry_breaking[k].count) << k;
  EXPECT_GT(defaults.symmetry_breaking[0].count, 0);
  const std::vector<std::string> off{"search.symmetry_breaking=false", "search.w.symmetry_count=7"};
  const Task t = load_task("mountaincar-rllab", off);
  for (int k = 0; k < kScheduledKinds; ++k) {
    EXPECT_EQ(t.search.symmetry_breaking[k].count, 0) << k;
    EXPECT_EQ(t.search.symmetry_breaking[k].std, defaults.symmetry_breaking[k].std) << k;
  }
  const std::vector<std::string> bad{"search.symmetry_breaking=0"};
  EXPECT_THAT(error_of([&] { load_task("mountaincar-rllab", bad); }),
              HasSubstr("search.symmetry_breaking"));
}

// A task derived from `base` (its `base` key) with the base's environment and inputs.
void expect_same_environment_and_sensory_mapping(const Task& task, const Task& base) {
  EXPECT_EQ(task.environment, base.environment);
  EXPECT_EQ(task.horizon, base.horizon);
  ASSERT_EQ(task.sensory.size(), base.sensory.size());
  for (std::size_t i = 0; i < base.sensory.size(); ++i) {
    EXPECT_EQ(task.sensory[i].observation, base.sensory[i].observation) << i;
    EXPECT_EQ(task.sensory[i].positive, base.sensory[i].positive) << i;
    EXPECT_EQ(task.sensory[i].negative, base.sensory[i].negative) << i;
    EXPECT_EQ(task.sensory[i].upper, base.sensory[i].upper) << i;
  }
}

// The rllab mountain car's first stage: the task itself with the work bonus on the velocity and
// a criterion on the training return (a circuit that pumps), and the trap its second stage
// names.
TEST(Task, TheRllabMountainCarsPumpingStageIsTheTaskWithAWorkBonus) {
  const Task pump = load_task("mountaincar-rllab-pump");
  const Task task = load_task("mountaincar-rllab");
  expect_same_environment_and_sensory_mapping(pump, task);
  EXPECT_EQ(pump.shaping.kind, ShapingSpec::Kind::work_bonus);
  EXPECT_EQ(pump.shaping.observation, 1);
  EXPECT_EQ(pump.shaping.action, 0);
  EXPECT_EQ(pump.shaping.scale, 10.0);
  EXPECT_FALSE(pump.success.on_environment_return);
  EXPECT_EQ(pump.success.threshold, 0.0);
  EXPECT_EQ(task.shaping.kind, ShapingSpec::Kind::none);
  EXPECT_NE(find_trap(task.success, -409.5), nullptr);  // the valley
  EXPECT_NE(find_trap(task.success, -175.4), nullptr);  // the one-sided pump
  EXPECT_EQ(find_trap(task.success, -300.0), nullptr);
  EXPECT_EQ(find_trap(task.success, -45.4), nullptr);
  EXPECT_TRUE(pump.success.traps.empty());  // `trap = []`: the base's traps are not the pump's
}

// Its second stage: the task itself from the first stage's trained circuit, without the noise
// that would undo its pump, and with the motor range up to 0 mV; the criterion and traps are the
// task's.
TEST(Task, TheRllabMountainCarsGoalStageStartsFromThePumpWithAWiderMotorRange) {
  const Task goal = load_task("mountaincar-rllab-goal");
  const Task task = load_task("mountaincar-rllab");
  expect_same_environment_and_sensory_mapping(goal, task);
  EXPECT_EQ(goal.circuit, "mountaincar-rllab-two-sided-pump");
  EXPECT_EQ(task.mapping.motor_v_hi, -20.0);
  EXPECT_EQ(goal.mapping.motor_v_hi, 0.0);
  EXPECT_EQ(goal.mapping.motor_v_lo, task.mapping.motor_v_lo);
  for (int k = 0; k < kScheduledKinds; ++k) {
    EXPECT_EQ(goal.search.symmetry_breaking[k].count, 0) << k;
    EXPECT_GT(task.search.symmetry_breaking[k].count, 0) << k;
  }
  EXPECT_EQ(goal.search.iterations, 12000);
  EXPECT_EQ(goal.shaping.kind, ShapingSpec::Kind::none);
  EXPECT_EQ(goal.success.on_environment_return, task.success.on_environment_return);
  EXPECT_EQ(goal.success.threshold, task.success.threshold);
  EXPECT_NE(find_trap(goal.success, -175.4), nullptr);  // the one-sided pump
}

// The goal stage starts from a pump that pushes both ways under its motor range (from one-sided
// pumps its last agents took 4 to 20 times as many iterations: docs/results.md, "A two-sided
// pump"), and pumps: the cart, started at the valley's bottom (x = 0), swings up both slopes.
TEST(Task, TheRllabMountainCarsGoalStageStartsFromATwoSidedPump) {
  const Task goal = load_task("mountaincar-rllab-goal");
  const Evaluator evaluator(goal, load_task_circuit(goal));
  int forward = 0, backward = 0, steps = 0;
  double lowest = 0, highest = 0;
  evaluator.episode(1, [&](const StepRecord& r) {
    ++steps;
    forward += r.action[0] > 0.01;
    backward += r.action[0] < -0.01;
    lowest = std::min(lowest, r.observation[0]);
    highest = std::max(highest, r.observation[0]);
  });
  EXPECT_GT(forward, steps / 5);
  EXPECT_GT(backward, steps / 5);
  EXPECT_LT(lowest, -0.3);
  EXPECT_GT(highest, 0.3);
}

// A task file's `base`: tables merge key by key, values and arrays ([[sensory]]) replace the
// base's, `--set` reaches inherited keys, and a chain of bases resolves in order.
TEST(Task, ABaseTaskIsMergedTableByTableWithArraysReplaced) {
  const test::TempDir dir;
  test::write_file(dir / "slow.toml",
                   "base = 'mountaincar-gym'\nname = 'slow'\nhorizon = 50\n[search]\n"
                   "iterations = 7\n[[sensory]]\nobservation = 1\npositive = 'ALM'\n"
                   "negative = 'PVD'\nbound = 0.05\n");
  test::write_file(dir / "slower.toml", "base = 'slow.toml'\nname = 'slower'\nhorizon = 40\n");
  const Task gym = load_task("mountaincar-gym");
  const Task slow = load_task((dir / "slow.toml").string());
  EXPECT_EQ(slow.name, "slow");
  EXPECT_EQ(slow.description, gym.description);
  EXPECT_EQ(slow.horizon, 50);
  EXPECT_EQ(slow.search.iterations, 7);
  EXPECT_EQ(slow.search.agents, gym.search.agents);  // the rest of [search] is the base's
  EXPECT_EQ(slow.search.schedule[0].start, gym.search.schedule[0].start);
  ASSERT_EQ(gym.sensory.size(), 2u);
  ASSERT_EQ(slow.sensory.size(), 1u);  // the array replaced, not merged
  EXPECT_EQ(slow.sensory[0].upper, 0.05);
  EXPECT_EQ(slow.success.traps.size(), gym.success.traps.size());
  const Task slower =
      load_task((dir / "slower.toml").string(), std::vector<std::string>{"search.iterations=9"});
  EXPECT_EQ(slower.horizon, 40);
  EXPECT_EQ(slower.search.iterations, 9);
  EXPECT_EQ(slower.sensory.size(), 1u);
}

// parking-4dof is parking with its own circuit and motor neurons (`base = "parking"`).
TEST(Task, ParkingWithFourMotorNeuronsIsParkingWithItsOwnCircuitAndMotors) {
  const Task parking = load_task("parking");
  const Task four = load_task("parking-4dof");
  expect_same_environment_and_sensory_mapping(four, parking);
  EXPECT_EQ(four.circuit, "parking-4dof");
  ASSERT_EQ(four.motor.size(), 2u);
  EXPECT_EQ(four.motor[0].positive, "FWD");
  EXPECT_EQ(four.motor[1].negative, "RGT");
  EXPECT_FALSE(parking.search.reevaluate);
  EXPECT_TRUE(four.search.reevaluate);  // as every recorded parking-4dof run
  EXPECT_EQ(four.search.refine_std_scale, 0.25);
  EXPECT_EQ(parking.search.refine_std_scale, 1.0);
  EXPECT_EQ(four.search.step_success_rate, parking.search.step_success_rate);  // inherited
  EXPECT_TRUE(parking.search.adapts_steps());
  EXPECT_EQ(four.success.threshold, parking.success.threshold);
}

// A base's circuit path is relative to the base's file; errors in a base's keys name the
// base's file and line.
TEST(Task, ABasesPathsAndErrorsAreItsOwnFiles) {
  const test::TempDir dir;
  std::filesystem::create_directories(dir / "sub");
  test::write_file(dir / "sub" / "base.toml",
                   "base = 'mountaincar-gym'\nname = 'base'\ncircuit = 'mine.ncp'\n");
  test::write_file(dir / "sub" / "mine.ncp", "");
  test::write_file(dir / "child.toml", "base = 'sub/base.toml'\nname = 'child'\n");
  const Task child = load_task((dir / "child.toml").string());
  EXPECT_EQ(std::filesystem::path(child.circuit), dir / "sub" / "mine.ncp");
  test::write_file(dir / "sub" / "bad.toml", "bogus = 1\n" + builtin_task_text("mountaincar-gym"));
  test::write_file(dir / "bad-child.toml", "base = 'sub/bad.toml'\nname = 'c'\n");
  const auto bad = error_of([&] { load_task((dir / "bad-child.toml").string()); });
  EXPECT_THAT(bad, HasSubstr((dir / "sub" / "bad.toml").string() + ":1: unknown key 'bogus'"));
}

// `ncp tasks --show T --resolved`: one document, bases merged, that reads back as the task
// (every setting a run records), the circuit of a base file by its absolute path.
TEST(Task, AResolvedTaskReadsBackAsTheSameTask) {
  const test::TempDir dir;
  for (const auto& name : builtin_task_names()) {
    const auto text = resolved_task_text(name);
    EXPECT_EQ(text.find("base ="), std::string::npos) << name;
    EXPECT_EQ(detail::resolved_task(parse_task(text, (dir / "r.toml").string())),
              detail::resolved_task(load_task(name)))
        << name;
  }
  std::filesystem::create_directories(dir / "sub");
  test::write_file(dir / "sub" / "base.toml",
                   "base = 'parking-4dof'\nname = 'base'\ncircuit = 'mine.ncp'\n");
  save_circuit(load_circuit("parking-4dof"), dir / "sub" / "mine.ncp");
  test::write_file(dir / "child.toml", "base = 'sub/base.toml'\nname = 'child'\nhorizon = 9\n");
  const auto child = (dir / "child.toml").string();
  const auto text = resolved_task_text(child);
  EXPECT_THAT(text, HasSubstr("circuit = '" + (dir / "sub" / "mine.ncp").string() + "'"));
  std::filesystem::create_directories(dir / "elsewhere");
  test::write_file(dir / "elsewhere" / "child.toml", text);
  EXPECT_EQ(detail::resolved_task(load_task((dir / "elsewhere" / "child.toml").string())),
            detail::resolved_task(load_task(child)));
  EXPECT_THAT(error_of([] { resolved_task_text("nope"); }),
              HasSubstr("nope: no such task file or built-in task"));
  // Floats with the fewest digits that read back as them, not toml++'s 17.
  const auto mountain_car = resolved_task_text("mountaincar-gym");
  EXPECT_THAT(mountain_car, HasSubstr("std_high = 0.3\n"));
  EXPECT_THAT(mountain_car, Not(HasSubstr("0.29999999999999999")));
  EXPECT_THAT(resolved_task_text("parking"), HasSubstr("step_success_rate = 0.05\n"));
}

TEST(Task, ABadBaseIsOneErrorNamingTheFileAndLine) {
  const test::TempDir dir;
  test::write_file(dir / "a.toml", "name = 'a'\nbase = 'b.toml'\n");
  test::write_file(dir / "b.toml", "name = 'b'\nbase = 'a.toml'\n");
  struct Case {
    std::string text, expected;
  } cases[] = {
      {"name = 'x'\nbase = 'nope'\n", "t.toml:2: base 'nope': no such task file in " +
                                          dir.path().string() + " or built-in task (built-ins: "},
      {"base = 'parking'\n", "t.toml:1: a task with a 'base' gives its own 'name'"},
      {"name = 'x'\nbase = 3\n", "t.toml:2: 'base' must be a string"},
      {"name = 'x'\nbase = 'a.toml'\n", "'base' chain longer than 16 tasks"},
      {"name = 'x'\nbase = 'parking'\nhorizon = 'long'\n", "t.toml:3: 'horizon' must be an"},
  };
  for (const auto& c : cases) {
    const auto message = error_of([&] { parse_task(c.text, (dir / "t.toml").string()); });
    EXPECT_THAT(message, HasSubstr(c.expected)) << "got: " << message;
  }
}

// nan and inf are valid TOML numbers but no valid setting (issue: they reached best.ncp).
TEST(Task, NonFiniteNumbersAreRefusedNamingTheKey) {
  for (const std::string key : {"search.w.symmetry_std", "shaping.scale", "model.motor_v_lo",
                                "model.motor_v_hi", "sensory[0].bound", "motor[0].bound",
                                "success.threshold", "search.w.std_high", "model.dt"}) {
    for (const std::string value : {"nan", "inf", "-inf"}) {
      const std::vector<std::string> set{key + "=" + value};
      const auto message = error_of([&] { load_task("invpend-roboschool", set); });
      EXPECT_THAT(message, HasSubstr("'" + key + "' must be a finite number"))
          << key << "=" << value << ": " << message;
    }
  }
}

// Finite but absurd values (1e308 overflows the first reward it scales) are refused too: every
// numeric key has a documented range (docs/task-format.md "Ranges").
TEST(Task, EveryNumberHasAFiniteRange) {
  struct Case {
    std::string set, expected;
  } cases[] = {
      {"shaping.scale=1e308", "'shaping.scale' must be between -1000000 and 1000000, got 1e+308"},
      {"model.dt=5", "'model.dt' must be between 0 and 1, got 5"},
      {"model.dt=0", "'model.dt' must be above 0, got 0"},
      {"model.motor_v_lo=-1e300", "'model.motor_v_lo' must be between -10000 and 10000"},
      {"model.motor_v_hi=1e5", "'model.motor_v_hi' must be between -10000 and 10000"},
      {"sensory[0].bound=1e300", "'sensory[0].bound' must be between 0 and 1000000000"},
      {"motor[0].bound=-1", "'motor[0].bound' must be above 0, got -1"},
      {"success.threshold=1e200", "'success.threshold' must be between"},
      {"search.w.std_high=1e9", "'search.w.std_high' must be between 0 and 1000"},
      {"search.w.symmetry_std=-1", "'search.w.symmetry_std' must be between 0 and 1000"},
      {"search.w.cap=2000000000", "'search.w.cap' must be at most 100000"},
      {"search.agents=1000000", "'search.agents' must be at most 10000"},
      {"search.step_success_rate=0.6", "'search.step_success_rate' must be between 0 and 0.5"},
      {"search.step_scale_min=0", "'search.step_scale_min' must be above 0, got 0"},
      {"search.step_scale_max=0.5", "'search.step_scale_max' must be between 1 and 1000"},
      {"search.restart_patience_growth=0.5",
       "'search.restart_patience_growth' must be between 1 and 1000"},
      {"search.estimate_rollouts=4",
       "'search.estimate_rollouts' and 'search.estimate_filter' go together"},
      {"search.estimate_filter=2000000", "'search.estimate_filter' must be at most 1000000"},
      {"horizon=2000000000", "'horizon' must be at most 10000000"},
      {"objective.rollouts=100000000", "'objective.rollouts' must be at most 1000000"},
      {"success.episodes=2000000000", "'success.episodes' must be at most 1000000"},
      {"sensory[0].observation=2000000000", "'sensory[0].observation' must be at most 1000000"},
  };
  for (const auto& c : cases) {
    const std::vector<std::string> set{c.set};
    const auto message = error_of([&] { load_task("invpend-roboschool", set); });
    EXPECT_THAT(message, HasSubstr(c.expected)) << c.set << ": " << message;
  }
}

TEST(Task, TheSearchsEstimatesHaveAtMostAsManyWorstEpisodesAsEpisodes) {
  const std::vector<std::string> set{"search.estimate_rollouts=2", "search.estimate_filter=3"};
  EXPECT_THAT(error_of([&] { load_task("invpend-roboschool", set); }),
              HasSubstr("'search.estimate_filter' (k = 3) cannot exceed "
                        "'search.estimate_rollouts' (N = 2)"));
}

// An error in a value given with --set names the option: the task file does not hold it (it
// used to say "tasks/parking.toml:1: ...", a line of the file that has nothing to do with it).
TEST(Task, AnErrorInASetValueNamesTheOption) {
  struct Case {
    std::string set, expected;
  } cases[] = {
      {"model.dt=nan", "--set model.dt: 'model.dt' must be a finite number"},
      {"horizon=x", "--set horizon: 'horizon' must be an integer"},
      {"search.w.std_low=0.9", "--set search.w.std_low: [search.w]: need std_low <= std_high"},
      {"objective.filter=50", "--set objective.filter: objective.filter (k = 50) cannot exceed"},
      {"model.gap_junctions=sideways", "--set model.gap_junctions: 'model.gap_junctions' must"},
      {"model.precision=float16",
       "--set model.precision: 'model.precision' must be \"float32\" or \"float64\", got "
       "\"float16\""},
      {"model.motor_v_lo=0", "--set model.motor_v_lo: 'model.motor_v_lo' must be below"},
      {"success.return=x", "--set success.return: 'success.return' must be"},
      {"bogus=1", "--set bogus: unknown key 'bogus'"},
      {"odel.dt=1", "--set odel.dt: unknown key 'odel'"},  // a table the option made
  };
  for (const auto& c : cases) {
    const std::vector<std::string> set{c.set};
    const auto message = error_of([&] { load_task("mountaincar-gym", set); });
    EXPECT_TRUE(message.starts_with(c.expected)) << c.set << ": " << message;
  }
  const std::vector<std::string> scale{"shaping.scale=1e308"};  // a task with [shaping]
  EXPECT_TRUE(error_of([&] {
                load_task("invpend-roboschool", scale);
              }).starts_with("--set shaping.scale: 'shaping.scale' must be between"));
  // The file's own errors still name the file and line.
  const auto message = error_of([] {
    parse_task(builtin_task_text("mountaincar-gym") + "\nbogus = 1\n", "t.toml",
               std::vector<std::string>{"horizon=10"});
  });
  EXPECT_TRUE(message.starts_with("t.toml:")) << message;
  // A table made by the option lacks its required keys (invpend-v5 has no [shaping]).
  const std::vector<std::string> shaping{"shaping.scale=0.5"};
  EXPECT_EQ(error_of([&] { load_task("invpend-v5", shaping); }),
            "--set shaping.scale: missing key 'shaping.kind'");
  // A second line in a value was parsed as another key and dropped without a word.
  const std::vector<std::string> two_lines{"horizon=100\nsearch.agents=3"};
  EXPECT_EQ(error_of([&] { load_task("mountaincar-gym", two_lines); }),
            "--set horizon: the value must be one line");
}

TEST(Task, OverridesChangeKeysBeforeValidation) {
  const std::vector<std::string> set{"model.sensory_saturation=true", "sensory[1].bound=0.3",
                                     "objective.filter=5", "search.w.start=8"};
  const Task t = load_task("mountaincar-gym", set);
  EXPECT_TRUE(t.mapping.saturate);
  EXPECT_EQ(t.sensory[1].upper, 0.3);
  EXPECT_EQ(t.objective.filter, 5);
  EXPECT_EQ(t.search.schedule[0].start, 8);
  EXPECT_EQ(t.solver.precision, Precision::float32);  // the default
  const std::vector<std::string> f64{"model.precision=float64"};
  EXPECT_EQ(load_task("mountaincar-gym", f64).solver.precision, Precision::float64);
  const std::vector<std::string> bad{"objective.filter=50"};
  EXPECT_THAT(error_of([&] { load_task("mountaincar-gym", bad); }), HasSubstr("cannot exceed"));
  const std::vector<std::string> malformed{"objective.filter"};
  EXPECT_THAT(error_of([&] { load_task("mountaincar-gym", malformed); }),
              HasSubstr("expected KEY=VALUE"));
}

TEST(Task, ErrorsNameTheFileAndKey) {
  const std::string good = builtin_task_text("mountaincar-gym");
  ASSERT_FALSE(good.empty());
  struct Case {
    std::string text;
    std::string expected;
  } cases[] = {
      {"bogus = 1\n" + good, "t.toml:1: unknown key 'bogus'"},
      {good + "\nbogus = 1\n", "unknown key 'success.trap[0].bogus'"},
      {good + "\n[objective.extra]\nx = 1\n", "unknown key 'objective.extra'"},
      {"name = 'x'\n", "missing key 'environment'"},
      {good.substr(0, good.find("[objective]")) +
           "[objective]\nrollouts = 20\n[success]\nthreshold=1\n",
       "missing key 'objective.filter'"},
      {"name = 'x'\nenvironment = [\n", "t.toml:2:"},
  };
  for (const auto& c : cases) {
    const auto message = error_of([&] { parse_task(c.text, "t.toml"); });
    EXPECT_THAT(message, HasSubstr(c.expected)) << "got: " << message;
  }
  const auto unknown = error_of([] { load_task("no-such-task"); });
  EXPECT_THAT(unknown, HasSubstr("no-such-task: no such task file or built-in task (built-ins: "));
  EXPECT_THAT(unknown, HasSubstr("mountaincar-gym"));
}

TEST(Task, InterfaceResolvesNeuronNames) {
  const Task t = load_task("mountaincar-gym");
  Circuit c;
  Neuron n;
  n.name = "PLM";
  c.add_neuron(n);
  const auto env = make_environment(t.environment);
  EXPECT_THAT(error_of([&] { make_interface(t, c, env->sizes()); }),
              HasSubstr("has no neuron 'AVM'"));
}

// A circuit with none of the task's names (a generated wiring) takes the channels on its
// sensory and motor neurons in index order, a pair per two-sided channel.
TEST(Task, ACircuitWithoutTheTasksNamesIsMappedInOrder) {
  const Task t = load_task("mountaincar-gym");
  Circuit c = load_circuit("tw");
  for (int i = 0; i < c.size(); ++i) c.rename_neuron(i, fmt::format("N{}", i));
  const auto env = make_environment(t.environment);
  const Interface io = make_interface(t, c, env->sizes());
  // TW's sensory neurons in index order: PVD 0, PLM 1, AVM 6, ALM 7; motor FWD 9, REV 10.
  EXPECT_EQ(io.clamped_neurons(), (std::vector<int>{0, 1, 6, 7}));
  EXPECT_EQ(io.motor_neurons(), (std::vector<int>{9, 10}));
  EXPECT_EQ(io.sensory()[1].positive, 6);
  EXPECT_EQ(io.sensory()[1].negative, 7);
  // And it trains: the interface is what the evaluator and trainer use.
  const auto result = Evaluator(t, c).episode(3);
  EXPECT_GT(result.steps, 0);
  Circuit small;
  Neuron s;
  s.name = "S0";
  s.role = Role::sensory;
  small.add_neuron(s);
  EXPECT_THAT(error_of([&] { make_interface(t, small, env->sizes()); }),
              HasSubstr("the task needs 4 sensory and 2 motor neurons, the circuit has 1 and 0"));
}

}  // namespace

// Every built-in task has ncp's own trained circuit (circuits/trained-TASK.ncp, `--circuit
// trained`), and it solves its task by the task's own success criterion, on fresh episodes of
// the default seed. HalfCheetah's, from a twentieth of the original's budget, does not yet: it
// scores what its file says.
TEST(Task, TrainedCircuitsMeetTheirTasksSuccessCriterion) {
  const std::map<std::string, double> below_threshold{{"halfcheetah", 2329.0}};
  int found = 0;
  for (const auto& name : builtin_task_names()) {
    const Task task = load_task(name);
    Circuit circuit;
    try {
      circuit = load_circuit_for_task(task, "trained");
    } catch (const Error& e) {
      ADD_FAILURE() << "every built-in task has ncp's own trained circuit: " << e.what();
      continue;
    }
    ++found;
    const auto results = Evaluator(task, circuit).episodes(episode_seeds(1, task.success.episodes));
    const auto returns = task.success.on_environment_return ? environment_returns(results)
                                                            : training_returns(results);
    const double mean = summarize(returns).mean;
    if (const auto below = below_threshold.find(name); below != below_threshold.end())
      EXPECT_NEAR(mean, below->second, 0.05) << name;
    else
      EXPECT_GE(mean, task.success.threshold) << name;
  }
  EXPECT_EQ(found, static_cast<int>(builtin_task_names().size()));
  EXPECT_EQ(load_circuit_for_task(load_task("mountaincar-gym"), "").name, "tw");  // the task's
}

}  // namespace ncp
