// `ncp export`: the generated C, compiled with the system C compiler, must compute what
// `ncp simulate` computes on the same observations (closed-loop traces of the tasks).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/task.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace {

using ncp::test::have_tool;
using ncp::test::quote;
using ncp::test::reference;
using ncp::test::run_cli;
using ncp::test::shell;
using ncp::test::slurp;
using ncp::test::TempDir;
using ncp::test::upper;
namespace fs = std::filesystem;

// Float32 against the double library. Potentials: 1e-5 relative, with a floor of 10 mV
// below which the error is compared as absolute (1e-4 mV; sensory potentials cross 0 mV).
// Actions: 1e-5 of the action's bound (a signed action is a difference of two activations
// and crosses 0, where no relative tolerance is meaningful).
constexpr double kTolerance = 1e-5;
constexpr double kPotentialFloor = 10.0;

bool has_task(const std::string& name) {
  const auto names = ncp::builtin_task_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

Table read_csv(const fs::path& path) {
  Table t;
  std::istringstream lines(slurp(path));
  std::string line;
  while (std::getline(lines, line)) {
    std::vector<std::string> fields;
    std::stringstream s(line);
    for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
    if (t.header.empty()) {
      t.header = fields;
      continue;
    }
    std::vector<double> row;
    for (const auto& f : fields) row.push_back(std::stod(f));
    t.rows.push_back(row);
  }
  return t;
}

// The observation columns of a trace, as an observations CSV for simulate and the C code.
void write_observations(const Table& trace, const fs::path& path, std::size_t max_rows) {
  std::vector<std::size_t> columns;
  for (std::size_t i = 0; i < trace.header.size(); ++i)
    if (trace.header[i].rfind("obs", 0) == 0) columns.push_back(i);
  std::ofstream out(path);
  out.precision(17);
  for (std::size_t k = 0; k < columns.size(); ++k)
    out << (k ? "," : "") << trace.header[columns[k]];
  out << "\n";
  for (std::size_t r = 0; r < std::min(max_rows, trace.rows.size()); ++r) {
    for (std::size_t k = 0; k < columns.size(); ++k)
      out << (k ? "," : "") << trace.rows[r][columns[k]];
    out << "\n";
  }
}

struct Case {
  std::string task;
  std::string circuit;  // a file
  std::string name;     // the export name
  std::string extra;    // more CLI arguments for export, trace and simulate (e.g. --set)
};

// Compiles examples/embedded/controller.c with the exported policy, strictly.
void compile_controller(const fs::path& dir, const std::string& name, const fs::path& program) {
  const auto example = ncp::test::source_dir() / "examples" / "embedded";
  const std::string command =
      "cc -std=c99 -Wall -Wextra -Werror -Wpedantic -Wshadow -Wconversion -Wdouble-promotion -O2 "
      "-I" +
      quote(dir) + " -I" + quote(example) + " -DNCP_POLICY=" + name +
      " -DNCP_POLICY_MACRO=" + upper(name) + " '-DNCP_POLICY_HEADER=\"" + name + ".h\"' " +
      quote(example / "controller.c") + " " + quote(example / "observation_csv.c") + " " +
      quote(dir / (name + ".c")) + " -o " + quote(program) + " -lm";
  ASSERT_EQ(shell(command, dir / "cc.log"), 0) << slurp(dir / "cc.log");
}

// Every action and potential of the C controller against `ncp simulate`.
void expect_same_outputs(const Table& simulated, const Table& exported,
                         const std::vector<double>& action_bounds, const std::string& what) {
  ASSERT_EQ(simulated.header, exported.header) << what;
  ASSERT_EQ(simulated.rows.size(), exported.rows.size()) << what;
  ASSERT_GT(simulated.rows.size(), 0u) << what;
  std::vector<double> worst(simulated.header.size(), 0.0);
  int failures = 0;
  for (std::size_t r = 0; r < simulated.rows.size(); ++r) {
    for (std::size_t c = 1; c < simulated.header.size(); ++c) {
      const double want = simulated.rows[r][c], got = exported.rows[r][c];
      const bool action = c <= action_bounds.size();
      const double scale =
          action ? action_bounds[c - 1] : std::max(std::abs(want), kPotentialFloor);
      const double error = std::abs(got - want) / scale;
      worst[c] = std::max(worst[c], error);
      if (!(error <= kTolerance) && failures++ < 5)
        ADD_FAILURE() << what << ": step " << r + 1 << " " << simulated.header[c] << ": C " << got
                      << ", library " << want << " (error " << error << " of its scale)";
    }
  }
  for (std::size_t c = 1; c < worst.size(); ++c)
    testing::Test::RecordProperty(what + "." + simulated.header[c], std::to_string(worst[c]));
}

// Largest |bound| of each action's motor channels; through an output projection, the most
// each action can reach: the sum over outputs of |bound x entry|.
std::vector<double> action_bounds(const std::string& task_name, const std::string& circuit) {
  const auto task = ncp::load_task(task_name);
  std::vector<double> bounds;
  if (task.projection.outputs > 0) {
    const ncp::Circuit loaded = ncp::load_circuit(circuit);
    const auto& out = loaded.projection().output;
    bounds.assign(out.cols, 0.0);
    for (const auto& m : task.motor)
      for (int a = 0; a < out.cols; ++a)
        bounds[a] += std::max(std::abs(m.lower), std::abs(m.upper)) * std::abs(out.at(m.action, a));
    return bounds;
  }
  for (const auto& m : task.motor) {
    if (static_cast<std::size_t>(m.action) >= bounds.size()) bounds.resize(m.action + 1, 0.0);
    bounds[m.action] = std::max({bounds[m.action], std::abs(m.lower), std::abs(m.upper)});
  }
  return bounds;
}

// export -> trace -> simulate and the compiled controller -> compare.
void check_against_simulate(const Case& c, const std::string& simulate_flags = "",
                            std::size_t max_rows = 100000) {
  if (!have_tool("cc")) GTEST_SKIP() << "no C compiler `cc` on this machine";
  TempDir dir;
  const std::string common = c.task + " --circuit " + quote(c.circuit) + " " + c.extra;
  const auto exported =
      run_cli("export " + common + " --out " + quote(dir.path()) + " --name " + c.name);
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_THAT(exported.out, HasSubstr("per step:"));
  const auto trace = run_cli("trace " + common + " --out " + quote(dir / "trace.csv"));
  ASSERT_EQ(trace.exit_code, 0) << trace.err;
  write_observations(read_csv(dir / "trace.csv"), dir / "obs.csv", max_rows);
  const auto simulated =
      run_cli("simulate " + common + " --observations " + quote(dir / "obs.csv") + " --out " +
              quote(dir / "sim.csv") + " " + simulate_flags);
  ASSERT_EQ(simulated.exit_code, 0) << simulated.err;
  compile_controller(dir.path(), c.name, dir / "controller");
  ASSERT_EQ(shell(quote(dir / "controller") + " --potentials " + simulate_flags + " <" +
                      quote(dir / "obs.csv") + " >" + quote(dir / "c.csv"),
                  dir / "run.log"),
            0)
      << slurp(dir / "run.log");
  expect_same_outputs(read_csv(dir / "sim.csv"), read_csv(dir / "c.csv"),
                      action_bounds(c.task, c.circuit), c.name);
}

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.task << " with " << c.circuit;
}

class ExportReference : public testing::TestWithParam<Case> {};

TEST_P(ExportReference, MatchesSimulateOnAClosedLoopTrace) {
  const Case& c = GetParam();
  if (!has_task(c.task)) GTEST_SKIP() << "task " << c.task << " is not built in yet";
  check_against_simulate(c);
}

INSTANTIATE_TEST_SUITE_P(
    Circuits, ExportReference,
    testing::Values(
        Case{"mountaincar-gym", reference("mountaincar_gym_tw_optimized.bnn"), "mountaincar", ""},
        Case{"invpend-roboschool", reference("invpend_roboschool_tw_optimized.bnn"), "invpend", ""},
        Case{"parking", reference("parking_tw_13neurons.bnn"), "parking", ""},
        // Both projections, the release's (its .projection beside the .bnn).
        Case{"halfcheetah", reference("halfcheetah_tw_optimized.bnn"), "halfcheetah", ""}),
    [](const testing::TestParamInfo<Case>& param) { return param.param.name; });

// The readings of the model that the reference circuits do not exercise.
TEST(Export, SaturatingOneSidedGapJunctionsWithoutWarmupMatchSimulate) {
  check_against_simulate({"mountaincar-gym", reference("mountaincar_gym_tw_optimized.bnn"),
                          "variant",
                          "--set model.sensory_saturation=true --set model.gap_junctions=one-sided "
                          "--set model.warmup_step=false --set model.motor_v_lo=-70"});
}

TEST(Export, NoWarmupFlagMatchesSimulateNoWarmup) {
  check_against_simulate(
      {"mountaincar-gym", reference("mountaincar_gym_tw_optimized.bnn"), "nowarm", ""},
      "--no-warmup", 200);
}

TEST(Export, HeldNeuronsStayAtTheirPotential) {
  TempDir dir;
  // DVA held at -50 mV (the original format's `const`).
  ncp::test::write_file(dir / "held.bnn",
                        slurp(reference("mountaincar_gym_tw_optimized.bnn")) + "\nconst 8 -50\n");
  check_against_simulate({"mountaincar-gym", (dir / "held.bnn").string(), "held", ""}, "", 300);
}

// No writable data (.data/.bss), no dependency beyond expf/asinf of <math.h>.
TEST(Export, ObjectHasNoWritableDataAndNeedsOnlyTheMathLibrary) {
  if (!have_tool("cc") || !have_tool("nm") || !have_tool("size"))
    GTEST_SKIP() << "needs cc, nm and size";
  if (!has_task("invpend-roboschool")) GTEST_SKIP() << "task invpend-roboschool not built in yet";
  TempDir dir;
  const auto r = run_cli("export invpend-roboschool --circuit " +
                         quote(reference("invpend_roboschool_tw_optimized.bnn")) + " --out " +
                         quote(dir.path()) + " --name pend --cc none");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const std::string source = slurp(dir / "pend.c") + slurp(dir / "pend.h");
  for (const char* forbidden : {"malloc", "double", "printf"})
    EXPECT_THAT(source, Not(HasSubstr(forbidden))) << forbidden;
  ASSERT_EQ(shell("cc -std=c99 -O2 -c " + quote(dir / "pend.c") + " -o " + quote(dir / "pend.o"),
                  dir / "cc.log"),
            0)
      << slurp(dir / "cc.log");
  ASSERT_EQ(shell("nm -u " + quote(dir / "pend.o"), dir / "undefined.txt"), 0);
  std::istringstream undefined(slurp(dir / "undefined.txt"));
  for (std::string type, symbol; undefined >> type >> symbol;)
    EXPECT_TRUE(symbol == "expf" || symbol == "asinf") << symbol;
  ASSERT_EQ(shell("size " + quote(dir / "pend.o"), dir / "size.txt"), 0);
  std::istringstream size(slurp(dir / "size.txt"));
  std::string header_line;
  std::getline(size, header_line);
  long text = 0, data = -1, bss = -1;
  size >> text >> data >> bss;
  EXPECT_GT(text, 0);
  EXPECT_EQ(data, 0);
  EXPECT_EQ(bss, 0);
}

// The header's stack figure covers at least the step's own frame as the compiler reports it.
TEST(Export, HeaderReportsMeasuredStackAndStateSize) {
  if (!have_tool("cc")) GTEST_SKIP() << "no C compiler `cc`";
  TempDir dir;
  const auto r = run_cli("export mountaincar-gym --circuit " +
                         quote(reference("mountaincar_gym_tw_optimized.bnn")) + " --out " +
                         quote(dir.path()) + " --name mc");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string header = slurp(dir / "mc.h");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(header, m, std::regex("#define MC_STEP_STACK_BYTES ([0-9]+)")))
      << header;
  const long reported = std::stol(m[1]);
  EXPECT_THAT(r.out, HasSubstr("stack of mc_step: " + std::to_string(reported) + " bytes"));
  ASSERT_EQ(shell("cd " + quote(dir.path()) + " && cc -std=c99 -O2 -fstack-usage -c mc.c -o mc.o",
                  dir / "cc.log"),
            0)
      << slurp(dir / "cc.log");
  const std::string stack_usage = slurp(dir / "mc.su");
  ASSERT_TRUE(std::regex_search(stack_usage, m, std::regex(":mc_step\\t([0-9]+)\\t")));
  EXPECT_GE(reported, std::stol(m[1]));
  EXPECT_LT(reported, 4096);  // a small, fixed frame
  // 11 potentials and the warm-up flag.
  EXPECT_THAT(r.out, HasSubstr("state: 48 bytes"));
  EXPECT_THAT(header, HasSubstr("#define MC_STATE_BYTES (sizeof(mc_state))"));
  // 21 of the 26 chemical synapses have a nonzero weight: 21 exp per solver step, 10 unfolds.
  EXPECT_THAT(r.out, HasSubstr("per step: 210 exp"));
}

// Two states stepped alternately give what each gives alone: no state shared in the code.
TEST(Export, IndependentStatesDoNotInterfere) {
  if (!have_tool("cc")) GTEST_SKIP() << "no C compiler `cc`";
  TempDir dir;
  ASSERT_EQ(run_cli("export mountaincar-gym --circuit " +
                    quote(reference("mountaincar_gym_tw_optimized.bnn")) + " --out " +
                    quote(dir.path()) + " --name mc --cc none")
                .exit_code,
            0);
  ncp::test::write_file(dir / "two.c", R"(#include <stdio.h>
#include "mc.h"
int main(void) {
  mc_state a, b, alone;
  float obs_a[2] = {-0.5f, 0.0f}, obs_b[2] = {0.3f, 0.04f}, ya[1], yb[1], y[1];
  int t;
  mc_init(&a);
  mc_init(&b);
  mc_init(&alone);
  for (t = 0; t < 200; ++t) {
    obs_a[1] = 0.0001f * (float)t;
    mc_step(&a, obs_a, ya);
    mc_step(&b, obs_b, yb);
    mc_step(&alone, obs_a, y);
    if (ya[0] != y[0]) return 1;
  }
  printf("%.9g %.9g\n", (double)ya[0], (double)yb[0]);
  return 0;
}
)");
  ASSERT_EQ(shell("cc -std=c99 -O2 -I" + quote(dir.path()) + " " + quote(dir / "two.c") + " " +
                      quote(dir / "mc.c") + " -o " + quote(dir / "two") + " -lm",
                  dir / "cc.log"),
            0)
      << slurp(dir / "cc.log");
  EXPECT_EQ(shell(quote(dir / "two"), dir / "run.log"), 0) << slurp(dir / "run.log");
}

// Configures and builds examples/embedded (warnings as errors) in DIR/build against the export
// NAME in DIR/exported; the exit code of cmake, its output in DIR/build.log.
int build_embedded_example(const fs::path& dir, const std::string& name) {
  const auto example = ncp::test::source_dir() / "examples" / "embedded";
  return shell("cmake -S " + quote(example) + " -B " + quote(dir / "build") +
                   " -DNCP_EXPORT_DIR=" + quote(dir / "exported") + " -DNCP_EXPORT_NAME=" + name +
                   " -DNCP_EXAMPLE_WERROR=ON && cmake --build " + quote(dir / "build"),
               dir / "build.log");
}

// The example's CMake project builds standalone against an export and its programs run, with
// ncp's own trained circuit: on a clean clone too (no ../shared).
TEST(Export, EmbeddedExampleBuildsWithCMakeAndRuns) {
  if (!have_tool("cc") || !have_tool("cmake")) GTEST_SKIP() << "needs cc and cmake";
  TempDir dir;
  const std::string circuit = "trained";
  ASSERT_EQ(run_cli("export mountaincar-gym --circuit " + circuit + " --out " +
                    quote(dir / "exported") + " --cc none")
                .exit_code,
            0);
  ASSERT_EQ(build_embedded_example(dir.path(), "mountaincar_gym"), 0) << slurp(dir / "build.log");
  ASSERT_EQ(
      run_cli("trace mountaincar-gym --circuit " + circuit + " --out " + quote(dir / "trace.csv"))
          .exit_code,
      0);
  write_observations(read_csv(dir / "trace.csv"), dir / "obs.csv", 100000);
  ASSERT_EQ(run_cli("simulate mountaincar-gym --circuit " + circuit + " --observations " +
                    quote(dir / "obs.csv") + " --out " + quote(dir / "sim.csv"))
                .exit_code,
            0);
  // At 2000 steps per second: the fixed-rate loop paces the steps.
  ASSERT_EQ(shell(quote(dir / "build" / "controller") + " --rate 2000 --potentials <" +
                      quote(dir / "obs.csv") + " >" + quote(dir / "c.csv"),
                  dir / "run.log"),
            0)
      << slurp(dir / "run.log");
  expect_same_outputs(read_csv(dir / "sim.csv"), read_csv(dir / "c.csv"), {1.0}, "cmake");
  ASSERT_EQ(shell(quote(dir / "build" / "step_timing") + " 2000 <" + quote(dir / "obs.csv"),
                  dir / "timing.txt"),
            0)
      << slurp(dir / "timing.txt");
  EXPECT_THAT(slurp(dir / "timing.txt"), HasSubstr("p99 "));
  // Bad input: a row of the wrong length names its line.
  ncp::test::write_file(dir / "bad.csv", "x,v\n0.1,0.2\n0.3\n");
  EXPECT_EQ(
      shell(quote(dir / "build" / "controller") + " <" + quote(dir / "bad.csv"), dir / "bad.log"),
      1);
  EXPECT_THAT(slurp(dir / "bad.log"), HasSubstr("line 3: expected 2 values"));
}

// An export named "policy" would define the example's own POLICY_* macros: its CMake refuses
// the name with one message instead of failing to compile.
TEST(Export, TheEmbeddedExampleRefusesTheNamePolicy) {
  if (!have_tool("cc") || !have_tool("cmake")) GTEST_SKIP() << "needs cc and cmake";
  TempDir dir;
  ASSERT_EQ(run_cli("export mountaincar-gym --circuit trained --name policy --cc none --out " +
                    quote(dir / "exported"))
                .exit_code,
            0);
  EXPECT_NE(build_embedded_example(dir.path(), "policy"), 0);
  EXPECT_THAT(slurp(dir / "build.log"), HasSubstr("clashes with the example's own POLICY_*"));
}

// The example builds against exported networks too (an MLP; an LSTM, whose state has cells),
// and its controller replays a traced episode of the network: the same actions, hidden units
// and cells as `ncp trace`, to float32's precision.
TEST(Export, EmbeddedExampleBuildsForNetworksAndReplaysTheirTraces) {
  if (!have_tool("cc") || !have_tool("cmake")) GTEST_SKIP() << "needs cc and cmake";
  for (const auto& [task, policy] :
       {std::pair<std::string, std::string>{"mountaincar-gym", "mlp:4"}, {"parking", "lstm:3"}}) {
    SCOPED_TRACE(task + " " + policy);
    TempDir dir;
    ASSERT_EQ(run_cli("train " + task + " --policy " + policy +
                      " --agents 1 --iterations 2 --seed 3 --out " + quote(dir / "run"))
                  .exit_code,
              0);
    const auto network = quote(dir / "run" / "best.json");
    ASSERT_EQ(run_cli("export " + task + " --circuit " + network + " --name net --cc none --out " +
                      quote(dir / "exported"))
                  .exit_code,
              0);
    ASSERT_EQ(build_embedded_example(dir.path(), "net"), 0) << slurp(dir / "build.log");
    ASSERT_EQ(
        run_cli("trace " + task + " --circuit " + network + " --out " + quote(dir / "trace.csv"))
            .exit_code,
        0);
    const Table trace = read_csv(dir / "trace.csv");
    write_observations(trace, dir / "obs.csv", 100000);
    ASSERT_EQ(shell(quote(dir / "build" / "controller") + " --potentials <" +
                        quote(dir / "obs.csv") + " >" + quote(dir / "c.csv"),
                    dir / "run.log"),
              0)
        << slurp(dir / "run.log");
    const Table exported = read_csv(dir / "c.csv");
    ASSERT_EQ(exported.rows.size(), trace.rows.size());
    ASSERT_GT(exported.header.size(), 2u);
    for (std::size_t c = 1; c < exported.header.size(); ++c) {
      const auto name = exported.header[c];
      const auto found = std::find(trace.header.begin(), trace.header.end(), name);
      ASSERT_NE(found, trace.header.end()) << name << " is not a column of ncp trace";
      const auto t = static_cast<std::size_t>(found - trace.header.begin());
      double worst = 0.0;
      for (std::size_t r = 0; r < trace.rows.size(); ++r)
        worst = std::max(worst, std::abs(exported.rows[r][c] - trace.rows[r][t]));
      EXPECT_LT(worst, kTolerance) << name;
    }
    if (policy.starts_with("lstm")) {
      EXPECT_THAT(exported.header, ::testing::Contains("cell2"));
    }
    ASSERT_EQ(shell(quote(dir / "build" / "step_timing") + " 1000 <" + quote(dir / "obs.csv"),
                    dir / "timing.txt"),
              0)
        << slurp(dir / "timing.txt");
    EXPECT_THAT(slurp(dir / "timing.txt"), HasSubstr("p99 "));
  }
}

TEST(Export, RejectsBadNamesAndUnknownTasks) {
  TempDir dir;
  const std::string circuit = quote(reference("mountaincar_gym_tw_optimized.bnn"));
  for (const char* name : {"1abc", "_x", "a-b", "static"}) {
    const auto r = run_cli("export mountaincar-gym --circuit " + circuit + " --out " +
                           quote(dir.path()) + " --name " + name);
    EXPECT_EQ(r.exit_code, 1) << name;
    EXPECT_THAT(r.err, HasSubstr(std::string("--name '") + name + "'"));
  }
  const auto r = run_cli("export no-such-task --out " + quote(dir.path()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("no-such-task"));
  const auto missing = run_cli("export mountaincar-gym --circuit " + circuit);
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_THAT(missing.err, HasSubstr("--out"));
}

}  // namespace
