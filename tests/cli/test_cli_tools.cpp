// ncp simulate, trace and circuit: outputs checked against the library.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "ncp/circuit_io.hpp"
#include "ncp/rollout.hpp"
#include "test_support.hpp"
#include "util/text.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace ncp {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<double> numbers(const std::string& line) {
  std::vector<double> out;
  for (auto field : detail::split(line, ',')) out.push_back(*detail::parse_double(field));
  return out;
}

const std::string kCircuit = test::reference("mountaincar_gym_tw_optimized.bnn").string();

TEST(CliSimulate, OpenLoopMatchesThePolicy) {
  test::TempDir dir;
  std::string obs = "position,velocity\n";
  std::vector<std::vector<double>> rows;
  for (int t = 0; t < 30; ++t) {
    rows.push_back({-0.5 + 0.01 * t, 0.002 * (t % 7) - 0.006});
    obs += std::to_string(rows.back()[0]) + "," + std::to_string(rows.back()[1]) + "\n";
  }
  test::write_file(dir / "obs.csv", obs);
  const auto r =
      test::run_cli("simulate mountaincar-gym --circuit " + kCircuit + " --observations " +
                    (dir / "obs.csv").string() + " --out " + (dir / "out.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = lines_of(read_text_file(dir / "out.csv"));
  ASSERT_EQ(out.size(), 31u);
  EXPECT_EQ(out[0], "step,action0,PVD,PLM,AVA,AVD,PVC,AVB,AVM,ALM,DVA,FWD,REV");
  const Task task = load_task("mountaincar-gym");
  const Circuit c = load_circuit(kCircuit);
  Policy policy(c, make_interface(task, c, make_environment(task.environment)->sizes()),
                task.solver);
  std::vector<double> action(1);
  std::vector<std::vector<double>> parsed;
  for (const auto& line : lines_of(obs))
    if (line[0] != 'p') parsed.push_back(numbers(line));
  policy.step(parsed[0], action);  // the task's warm-up step
  for (int t = 0; t < 30; ++t) {
    policy.step(parsed[t], action);
    const auto row = numbers(out[t + 1]);
    EXPECT_EQ(row[0], t + 1);
    EXPECT_DOUBLE_EQ(row[1], action[0]);
    for (int n = 0; n < 11; ++n) EXPECT_DOUBLE_EQ(row[2 + n], policy.potentials()[n]);
  }
}

TEST(CliSimulate, RejectsMalformedObservations) {
  test::TempDir dir;
  test::write_file(dir / "bad.csv", "x,v\n0.1,0.2\n0.3\n");
  const auto r =
      test::run_cli("simulate mountaincar-gym --observations " + (dir / "bad.csv").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("bad.csv:3: expected 2 values"));
  test::write_file(dir / "text.csv", "x,v\n0.1,abc\n");
  const auto t =
      test::run_cli("simulate mountaincar-gym --observations " + (dir / "text.csv").string());
  EXPECT_THAT(t.err, HasSubstr("text.csv:2: not a row of numbers"));
}

TEST(CliTrace, OneEpisodeWithPotentialsByName) {
  test::TempDir dir;
  const auto r = test::run_cli("trace mountaincar-gym --circuit " + kCircuit + " --seed 4 --out " +
                               (dir / "trace.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = lines_of(read_text_file(dir / "trace.csv"));
  EXPECT_EQ(
      out[0],
      "step,obs0,obs1,action0,reward,training_reward,PVD,PLM,AVA,AVD,PVC,AVB,AVM,ALM,DVA,FWD,REV");
  const Task task = load_task("mountaincar-gym");
  const auto episode = Evaluator(task, load_circuit(kCircuit)).episode(4);
  ASSERT_EQ(out.size(), static_cast<std::size_t>(episode.steps) + 1);
  double total = 0;
  for (std::size_t i = 1; i < out.size(); ++i) total += numbers(out[i])[4];
  EXPECT_NEAR(total, episode.environment_return, 1e-9);
  EXPECT_THAT(r.out, HasSubstr("terminated"));
}

TEST(CliCircuit, ShowAndConvert) {
  test::TempDir dir;
  const auto show = test::run_cli("circuit show tw");
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_THAT(show.out, HasSubstr("11 neurons, 28 synapses"));
  EXPECT_THAT(show.out, Not(HasSubstr("projection")));
  const auto cheetah = test::reference("halfcheetah_tw_optimized.bnn").string();
  const auto projected = test::run_cli("circuit show " + cheetah);
  EXPECT_THAT(projected.out, HasSubstr("input projection (observation x inputs): 17 x 2"));
  EXPECT_THAT(projected.out, HasSubstr("    1      18.42     -4.452\n"));
  EXPECT_THAT(projected.out, HasSubstr("output projection (outputs x actions): 2 x 6"));
  // A .bnn converted to .ncp keeps the projection it brought from its .projection file.
  ASSERT_EQ(test::run_cli("circuit convert " + cheetah + " " + (dir / "hc.ncp").string()).exit_code,
            0);
  EXPECT_EQ(load_circuit((dir / "hc.ncp").string()).projection(),
            load_circuit(cheetah).projection());
  const auto convert =
      test::run_cli("circuit convert " + kCircuit + " " + (dir / "mc.ncp").string());
  ASSERT_EQ(convert.exit_code, 0) << convert.err;
  EXPECT_EQ(load_circuit((dir / "mc.ncp").string()).parameters(),
            load_circuit(kCircuit).parameters());
  const auto tasks = test::run_cli("tasks");
  EXPECT_THAT(tasks.out, HasSubstr("mountaincar-gym"));
  // Columns never run together, whatever the longest environment id.
  EXPECT_THAT(tasks.out, HasSubstr("RoboschoolInvertedPendulum-v1  Roboschool"));
  const auto template_text = test::run_cli("tasks --show mountaincar-gym");
  EXPECT_THAT(template_text.out, HasSubstr("[objective]"));
  // --resolved: parking-4dof with the keys it inherits from parking.
  const auto resolved = test::run_cli("tasks --show parking-4dof --resolved");
  ASSERT_EQ(resolved.exit_code, 0) << resolved.err;
  EXPECT_THAT(resolved.out, HasSubstr("horizon = 320"));
  EXPECT_THAT(resolved.out, Not(HasSubstr("base =")));
  const auto alone = test::run_cli("tasks --resolved");
  EXPECT_NE(alone.exit_code, 0);
  EXPECT_THAT(alone.err, HasSubstr("--show"));
  const auto not_built_in = test::run_cli("tasks --show nope");
  EXPECT_NE(not_built_in.exit_code, 0);
  EXPECT_THAT(not_built_in.err, HasSubstr("no built-in task 'nope' (a task file is shown with "
                                          "--resolved"));
  const auto unknown = test::run_cli("tasks --show nope --resolved");
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_THAT(unknown.err, HasSubstr("nope: no such task file or built-in task"));
}

TEST(CliCircuit, GenerateWritesACircuitThatLoads) {
  test::TempDir dir;
  const auto out = (dir / "random.ncp").string();
  const auto r = test::run_cli("circuit generate random --seed 3 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("11 neurons (4 sensory, 3 inter, 2 command, 2 motor), 28 synapses"));
  const Circuit c = load_circuit(out);
  EXPECT_EQ(c.size(), 11);
  EXPECT_EQ(c.synapses().size(), 28u);
  EXPECT_EQ(c.neurons()[1].name, "PLM");  // TW-sized: the TW names, so TW's tasks map onto it
  const auto again = (dir / "again.ncp").string();
  ASSERT_EQ(test::run_cli("circuit generate random --seed 3 --out " + again).exit_code, 0);
  EXPECT_EQ(test::slurp(out), test::slurp(again));
  const auto ncp = test::run_cli(
      "circuit generate ncp --sensory 6 --inter 5 --command 4 "
      "--motor 2 --sensory-fanout 3 --out " +
      (dir / "ncp.ncp").string());
  ASSERT_EQ(ncp.exit_code, 0) << ncp.err;
  EXPECT_EQ(load_circuit((dir / "ncp.ncp").string()).neurons()[0].name, "S0");
}

TEST(CliCircuit, GenerateRefusesBadInputWithOneMessage) {
  test::TempDir dir;
  const auto out = (dir / "x.ncp").string();
  const auto fanout =
      test::run_cli("circuit generate ncp --inter 3 --sensory-fanout 4 --out " + out);
  EXPECT_NE(fanout.exit_code, 0);
  EXPECT_EQ(fanout.err,
            "ncp: error: the sensory fan-out 4 is larger than the 3 inter neurons it picks from\n");
  const auto kind = test::run_cli("circuit generate lattice --out " + out);
  EXPECT_NE(kind.exit_code, 0);
  EXPECT_THAT(kind.err, HasSubstr("lattice"));
  const auto foreign = test::run_cli("circuit generate full --synapses 3 --out " + out);
  EXPECT_NE(foreign.exit_code, 0);
  EXPECT_THAT(foreign.err, HasSubstr("--synapses does not apply to KIND full"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace ncp
