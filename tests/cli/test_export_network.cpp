// `ncp export` of baseline network policies (mlp, lstm): the generated C, compiled with the
// system C compiler, must compute the actions ncp's own NetworkPolicy computes, step by step,
// on the observations of real episodes of the task. The networks are built here with known
// weights (nothing is trained), saved as network files and exported through the real binary.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "ncp/environment.hpp"
#include "ncp/network.hpp"
#include "ncp/rollout.hpp"
#include "ncp/task.hpp"
#include "ncp/trainable.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace {

using ncp::test::have_tool;
using ncp::test::quote;
using ncp::test::run_cli;
using ncp::test::shell;
using ncp::test::slurp;
using ncp::test::TempDir;
using ncp::test::upper;
using ncp::test::write_file;
namespace fs = std::filesystem;

// Float32 against the double library: an action may differ by 1e-4 of its value plus 1e-5 in
// the environment's units (every action bound of these tasks is at most 1, so that is at most
// 1e-5 of the bound). The C code rounds the observation, each weight and each partial sum to
// float32 (relative 6e-8 each); an output of these networks sums at most 18 products of
// magnitude below a few units, so rounding alone stays near 1e-6 even where the action
// crosses 0 (where no relative tolerance means anything), and the lstm's recurrence does not
// amplify it (its forget gate is below 1). An error in the mapping or the arithmetic (a wrong
// bound, clamp, gate order or weight) is of order 1e-2 and above.
constexpr double kRelative = 1e-4;
constexpr double kAbsolute = 1e-5;

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

struct NetworkCase {
  std::string task;
  std::string spec;
  std::string name;                         // the export name
  std::vector<std::string> overrides = {};  // --set KEY=VALUE: the export and the reference
  double amplitude = 1.5;                   // of the weights: enough to use tanh's curved range
  int episodes = 2;
  // Whose episodes give the observations: the network's own, or (where an untrained network
  // drops the pole within a few steps) ncp's trained circuit of the task.
  bool trained_circuit_drives = false;
};

// Known weights, deterministic and within the bounds: none zero (|w| >= 0.05 of amplitude),
// both signs, no two layers alike.
std::vector<double> pattern_weights(std::size_t count, double amplitude) {
  std::vector<double> w(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double s = std::sin(0.7 * static_cast<double>(i) + 0.3);
    w[i] = amplitude * (s >= 0 ? 0.05 + 0.95 * s : -0.05 + 0.95 * s);
  }
  return w;
}

ncp::Network make_test_network(const ncp::Task& task, const NetworkCase& c,
                               ncp::VectorSizes sizes) {
  ncp::Network network = ncp::make_network(task, ncp::parse_network_spec(c.spec), sizes);
  network.set_parameters(pattern_weights(network.parameter_count(), c.amplitude));
  return network;
}

using Rows = std::vector<std::vector<double>>;

// The observations of real episodes (seeds 1, 2, ...) of the network on the task's
// environment, and the actions NetworkPolicy took on them.
struct Episodes {
  std::vector<Rows> observations, actions;
};

Episodes record_episodes(const ncp::Task& task, const ncp::Trainable& driver, int count) {
  const ncp::Evaluator evaluator(task, driver);
  Episodes e;
  for (int k = 0; k < count; ++k) {
    Rows obs, act;
    evaluator.episode(static_cast<std::uint64_t>(k + 1), [&](const ncp::StepRecord& r) {
      obs.emplace_back(r.observation.begin(), r.observation.end());
      act.emplace_back(r.action.begin(), r.action.end());
    });
    e.observations.push_back(std::move(obs));
    e.actions.push_back(std::move(act));
  }
  return e;
}

// The observation rows for the C driver, with "reset" between episodes.
std::string observation_text(const Episodes& e) {
  std::ostringstream out;
  out.precision(17);
  for (std::size_t k = 0; k < e.observations.size(); ++k) {
    if (k > 0) out << "reset\n";
    for (const auto& row : e.observations[k]) {
      for (std::size_t i = 0; i < row.size(); ++i) out << (i ? " " : "") << row[i];
      out << "\n";
    }
  }
  return out.str();
}

// Reads observation rows (or "reset") from argv[1], prints one row of actions per step.
constexpr const char* kDriver = R"(#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "@.h"
int main(int argc, char **argv) {
  @_state state;
  float obs[@@_OBSERVATIONS], action[@@_ACTIONS];
  char word[64];
  int i;
  FILE *in = argc > 1 ? fopen(argv[1], "r") : NULL;
  if (!in) return 2;
  @_init(&state);
  @_reset(&state);
  while (fscanf(in, "%63s", word) == 1) {
    if (strcmp(word, "reset") == 0) {
      @_reset(&state);
      printf("reset\n");
      continue;
    }
    obs[0] = strtof(word, NULL);
    for (i = 1; i < @@_OBSERVATIONS; ++i)
      if (fscanf(in, "%f", &obs[i]) != 1) return 3;
    @_step(&state, obs, action);
    for (i = 0; i < @@_ACTIONS; ++i) printf("%s%.9g", i ? " " : "", (double)action[i]);
    printf("\n");
  }
  return fclose(in) == 0 ? 0 : 4;
}
)";

// The strict flags of the circuit export's test (compile_controller in test_export.cpp).
const std::string kStrictCc =
    "cc -std=c99 -O2 -Wall -Wextra -Werror -Wpedantic -Wshadow -Wconversion -Wdouble-promotion";

// Compiles the export with the driver, runs it on `observations`; the action rows per episode.
std::vector<Rows> run_exported(const fs::path& dir, const std::string& name,
                               const std::string& observations) {
  write_file(dir / "driver.c", replace_all(replace_all(kDriver, "@@", upper(name)), "@", name));
  write_file(dir / "obs.txt", observations);
  const std::string cc = kStrictCc + " -I" + quote(dir) + " " + quote(dir / "driver.c") + " " +
                         quote(dir / (name + ".c")) + " -o " + quote(dir / "driver") + " -lm";
  EXPECT_EQ(shell(cc, dir / "cc.log"), 0) << slurp(dir / "cc.log");
  EXPECT_EQ(shell(quote(dir / "driver") + " " + quote(dir / "obs.txt") + " >" +
                      quote(dir / "actions.txt"),
                  dir / "run.log"),
            0)
      << slurp(dir / "run.log");
  std::vector<Rows> episodes(1);
  std::istringstream lines(slurp(dir / "actions.txt"));
  for (std::string line; std::getline(lines, line);) {
    if (line == "reset") {
      episodes.emplace_back();
      continue;
    }
    std::istringstream values(line);
    std::vector<double> row;
    for (double v; values >> v;) row.push_back(v);
    episodes.back().push_back(row);
  }
  return episodes;
}

struct Comparison {
  double worst = 0;                // largest |C - library| over every action of every step
  long actions = 0, interior = 0;  // interior: strictly inside the clip range (not saturated)
};

// The largest magnitude each action reaches: its clip bound, when it saturates at all.
std::vector<double> largest_actions(const std::vector<Rows>& episodes) {
  std::vector<double> largest;
  for (const auto& rows : episodes)
    for (const auto& row : rows) {
      largest.resize(std::max(largest.size(), row.size()), 0.0);
      for (std::size_t a = 0; a < row.size(); ++a)
        largest[a] = std::max(largest[a], std::abs(row[a]));
    }
  return largest;
}

Comparison compare_actions(const std::vector<Rows>& want, const std::vector<Rows>& got,
                           const std::string& what) {
  Comparison c;
  int failures = 0;
  const auto largest = largest_actions(want);
  EXPECT_EQ(got.size(), want.size()) << what;
  for (std::size_t e = 0; e < std::min(want.size(), got.size()); ++e) {
    EXPECT_EQ(got[e].size(), want[e].size()) << what << " episode " << e;
    for (std::size_t t = 0; t < std::min(want[e].size(), got[e].size()); ++t) {
      EXPECT_EQ(got[e][t].size(), want[e][t].size()) << what;
      for (std::size_t a = 0; a < std::min(want[e][t].size(), got[e][t].size()); ++a) {
        const double w = want[e][t][a], error = std::abs(got[e][t][a] - w);
        c.worst = std::max(c.worst, error);
        ++c.actions;
        c.interior += std::abs(w) > 1e-3 && std::abs(w) < 0.999 * largest[a] ? 1 : 0;
        if (!(error <= kRelative * std::abs(w) + kAbsolute) && failures++ < 5)
          ADD_FAILURE() << what << ": episode " << e + 1 << " step " << t + 1 << " action " << a
                        << ": C " << got[e][t][a] << ", ncp " << w;
      }
    }
  }
  return c;
}

std::string set_flags(const std::vector<std::string>& overrides) {
  std::string flags;
  for (const auto& o : overrides) flags += " --set " + o;
  return flags;
}

// The export's actions against NetworkPolicy's on the observations of real episodes.
void check_against_network_policy(const NetworkCase& c) {
  if (!have_tool("cc")) GTEST_SKIP() << "no C compiler `cc` on this machine";
  TempDir dir;
  const ncp::Task task = ncp::load_task(c.task, c.overrides);
  const ncp::VectorSizes sizes = ncp::make_environment(task.environment)->sizes();
  const ncp::Network network = make_test_network(task, c, sizes);
  ncp::save_network(network, dir / "network.json");
  const auto exported =
      run_cli("export " + c.task + " --circuit " + quote(dir / "network.json") +
              set_flags(c.overrides) + " --out " + quote(dir.path()) + " --name " + c.name);
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_EQ(exported.err, "");  // the stack measurement worked
  EXPECT_THAT(exported.out, HasSubstr("policy: " + c.spec + " (" +
                                      std::to_string(network.parameter_count()) + " weights)"));
  const Episodes episodes = record_episodes(
      task,
      c.trained_circuit_drives ? ncp::Trainable(ncp::load_circuit_for_task(task, "trained"))
                               : ncp::Trainable(network),
      c.episodes);
  // The reference: NetworkPolicy reset before each episode, as each episode starts with one.
  std::vector<Rows> want;
  ncp::NetworkPolicy policy(task, network, sizes);
  for (std::size_t e = 0; e < episodes.observations.size(); ++e) {
    policy.reset();
    Rows rows;
    for (const auto& obs : episodes.observations[e]) {
      std::vector<double> action(static_cast<std::size_t>(sizes.action));
      policy.step(obs, action);
      rows.push_back(action);
    }
    if (!c.trained_circuit_drives) {
      ASSERT_EQ(rows, episodes.actions[e]) << "the episode's actions";
    }
    want.push_back(std::move(rows));
  }
  const auto got = run_exported(dir.path(), c.name, observation_text(episodes));
  const Comparison result = compare_actions(want, got, c.name);
  std::ostringstream worst;
  worst << std::scientific << std::setprecision(2) << result.worst;
  testing::Test::RecordProperty(c.name + ".worst_action_difference", worst.str());
  testing::Test::RecordProperty(c.name + ".actions", std::to_string(result.actions));
  testing::Test::RecordProperty(c.name + ".interior", std::to_string(result.interior));
  // A meaningful comparison: most actions are not at a clip bound, where errors would vanish.
  EXPECT_GT(result.interior, result.actions / 4) << c.name;
}

void PrintTo(const NetworkCase& c, std::ostream* os) {
  *os << c.spec << " on " << c.task;
}

class ExportNetwork : public testing::TestWithParam<NetworkCase> {};

TEST_P(ExportNetwork, MatchesNetworkPolicyOnRealEpisodes) {
  check_against_network_policy(GetParam());
}

INSTANTIATE_TEST_SUITE_P(
    Networks, ExportNetwork,
    testing::Values(
        NetworkCase{"mountaincar-gym", "mlp:4", "mc_mlp", {}, 0.5},
        // Saturating inputs: the velocity (bound 0.02) clips at 1 often.
        NetworkCase{
            "mountaincar-gym", "mlp:4", "mc_saturating", {"model.sensory_saturation=true"}, 0.5},
        NetworkCase{"mountaincar-gym", "mlp", "mc_linear", {}, 0.3},
        // arcsin on obs[3], two channels, two hidden layers.
        NetworkCase{"invpend-roboschool", "mlp:3,2", "invpend_mlp", {}, 0.5, 2, true},
        // Its own episodes: the pole falls to 0.2 rad, where asin(x) differs from x by 0.7%.
        NetworkCase{"invpend-roboschool", "mlp:3,2", "invpend_falling", {}, 0.5, 10},
        NetworkCase{"cartpole-rllab", "lstm:3", "cartpole_lstm", {}, 1.5, 2, true},
        // One-sided sensory channels and a one-sided motor channel.
        NetworkCase{"parking", "lstm:3", "parking_lstm", {}},
        // A projection task: raw observation in, actions clipped to [-1, 1].
        NetworkCase{"halfcheetah", "mlp:4", "cheetah_mlp", {}, 0.3}),
    [](const testing::TestParamInfo<NetworkCase>& param) { return param.param.name; });

// The header's stack figure covers the step's frame (and its advance's, if not inlined) as
// the compiler reports it; compiles DIR/pk.c into DIR/pk.o.
void expect_stack_figure(const fs::path& dir, const std::string& header) {
  std::smatch m;
  ASSERT_TRUE(std::regex_search(header, m, std::regex("#define PK_STEP_STACK_BYTES ([0-9]+)")));
  const long reported = std::stol(m[1]);
  ASSERT_EQ(shell("cd " + quote(dir) + " && cc -std=c99 -O2 -fstack-usage -c pk.c -o pk.o",
                  dir / "cc.log"),
            0)
      << slurp(dir / "cc.log");
  const std::string stack_usage = slurp(dir / "pk.su");
  ASSERT_TRUE(std::regex_search(stack_usage, m, std::regex(":pk_step\\t([0-9]+)\\t")));
  long frames = std::stol(m[1]);
  if (std::regex_search(stack_usage, m, std::regex(":pk_advance\\t([0-9]+)\\t")))
    frames += std::stol(m[1]);  // not inlined: its frame is below the step's
  EXPECT_GE(reported, frames);
  EXPECT_LT(reported, 4096);
}

// No writable data (.data/.bss), no dependency beyond tanhf/expf of <math.h>.
void expect_self_contained_object(const fs::path& object, const fs::path& dir) {
  ASSERT_EQ(shell("nm -u " + quote(object), dir / "undefined.txt"), 0);
  std::istringstream undefined(slurp(dir / "undefined.txt"));
  for (std::string type, symbol; undefined >> type >> symbol;)
    EXPECT_TRUE(symbol == "expf" || symbol == "tanhf") << symbol;
  ASSERT_EQ(shell("size " + quote(object), dir / "size.txt"), 0);
  std::istringstream size(slurp(dir / "size.txt"));
  std::string header_line;
  std::getline(size, header_line);
  long text = 0, data = -1, bss = -1;
  size >> text >> data >> bss;
  EXPECT_GT(text, 0);
  EXPECT_EQ(data, 0);
  EXPECT_EQ(bss, 0);
}

TEST(ExportNetwork, HeaderFiguresAndObjectDependencies) {
  if (!have_tool("cc") || !have_tool("nm") || !have_tool("size"))
    GTEST_SKIP() << "needs cc, nm and size";
  TempDir dir;
  const ncp::Task task = ncp::load_task("parking");
  const auto sizes = ncp::make_environment(task.environment)->sizes();
  ncp::save_network(make_test_network(task, {"parking", "lstm:3", "pk"}, sizes), dir / "lstm.json");
  const auto r = run_cli("export parking --circuit " + quote(dir / "lstm.json") + " --out " +
                         quote(dir.path()) + " --name pk");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // lstm:3: h and c, 6 floats; per unit 3 sigmoids (exp) and 2 tanh.
  EXPECT_THAT(r.out, HasSubstr("state: 24 bytes"));
  EXPECT_THAT(r.out, HasSubstr("per step: 9 exp, 0 asin, 6 tanh"));
  const std::string header = slurp(dir / "pk.h"), source = slurp(dir / "pk.c");
  for (const char* line :
       {"#define PK_OBSERVATIONS ", "#define PK_ACTIONS 2 ", "#define PK_HIDDEN 3 ",
        "#define PK_WARMUP_STEP 0 ", "void pk_reset(pk_state *state);",
        "void pk_step(pk_state *state, const float *obs, float *action);"})
    EXPECT_THAT(header, HasSubstr(line));
  for (const char* forbidden : {"malloc", "double", "printf"})
    EXPECT_THAT(source + header, Not(HasSubstr(forbidden))) << forbidden;
  expect_stack_figure(dir.path(), header);
  expect_self_contained_object(dir / "pk.o", dir.path());
}

TEST(ExportNetwork, CountsTanhUnitsOfAnMlp) {
  TempDir dir;
  const ncp::Task task = ncp::load_task("mountaincar-gym");
  const auto sizes = ncp::make_environment(task.environment)->sizes();
  ncp::save_network(make_test_network(task, {"mountaincar-gym", "mlp:4", "mc"}, sizes),
                    dir / "mlp.json");
  const auto r = run_cli("export mountaincar-gym --circuit " + quote(dir / "mlp.json") + " --out " +
                         quote(dir.path()) + " --cc none");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("policy: mlp:4 (17 weights)"));
  // 4 tanh units of 2 inputs and one output of 4: 8 + 4 multiplies and 8 + 4 + 4 + 1 adds,
  // one multiply by 1 / 0.02 for the velocity (the bounds of 1 need none) and the action's
  // add; symmetric bounds need no sign test: only the output's clamp compares.
  EXPECT_THAT(r.out, HasSubstr("per step: 0 exp, 0 asin, 4 tanh, 13 multiplies, 18 adds, 0 "
                               "divides, 2 comparisons"));
  EXPECT_THAT(r.out, HasSubstr("state: 16 bytes"));
  EXPECT_THAT(r.out, Not(HasSubstr("warm-up")));
  EXPECT_THAT(slurp(dir / "mountaincar_gym.h"),
              HasSubstr("#define MOUNTAINCAR_GYM_ACTIVATIONS 4 "));
}

// A network whose sizes are not the task's is refused with NetworkPolicy's message.
TEST(ExportNetwork, RejectsANetworkOfAnotherTask) {
  TempDir dir;
  const ncp::Task task = ncp::load_task("mountaincar-gym");
  const auto sizes = ncp::make_environment(task.environment)->sizes();
  ncp::save_network(make_test_network(task, {"mountaincar-gym", "mlp:4", "mc"}, sizes),
                    dir / "mlp.json");
  const auto r = run_cli("export parking --circuit " + quote(dir / "mlp.json") + " --out " +
                         quote(dir / "out") + " --cc none");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("the task's channels need 4 and 2"));
  EXPECT_FALSE(fs::exists(dir / "out" / "parking.c"));
}

}  // namespace
