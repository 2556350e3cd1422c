// Learned linear projections (the original's HalfCheetah): the circuit carries them, files keep
// them, the interface maps through them and the trainer perturbs them (search.md).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>

#include <cmath>
#include <string>
#include <vector>

#include "ncp/circuit_io.hpp"
#include "ncp/environment.hpp"
#include "ncp/error.hpp"
#include "ncp/interface.hpp"
#include "ncp/rollout.hpp"
#include "ncp/search.hpp"
#include "test_support.hpp"

namespace ncp {
namespace {

using test::error_of;

Projection small_projection() {
  Projection p;
  p.input = {3, 2, {0.5, -1.0, 2.0, 0.25, -0.125, 3.0}};
  p.output = {2, 3, {1.0, -2.0, 0.1, 4.0, 0.5, -1.0 / 3}};
  return p;
}

Circuit tw_with(const Projection& p) {
  Circuit c = load_circuit("tw");
  c.set_projection(p);
  return c;
}

TEST(Projection, IsPartOfTheParameterVector) {
  const Circuit plain = load_circuit("tw");
  const Circuit c = tw_with(small_projection());
  EXPECT_EQ(c.parameter_count(), plain.parameter_count() + 12);
  const auto layout = c.parameter_layout();
  ASSERT_EQ(layout.size(), c.parameter_count());
  EXPECT_EQ(layout.back().kind, ParameterKind::projection);
  EXPECT_EQ(layout.back().entry, 11);
  auto values = c.parameters();
  EXPECT_EQ(values[plain.parameter_count()], 0.5);  // input first, row-major
  EXPECT_EQ(values.back(), -1.0 / 3);
  values[plain.parameter_count() + 6] = 7.0;  // the output's first entry
  Circuit edited = c;
  edited.set_parameters(values);
  EXPECT_EQ(edited.projection().output.at(0, 0), 7.0);
  EXPECT_EQ(edited.projection().input, c.projection().input);
}

TEST(Projection, BadMatricesAreRefused) {
  Circuit c = load_circuit("tw");
  Projection p;
  p.input = {3, 2, {1, 2, 3}};
  EXPECT_NE(error_of([&] { c.set_projection(p); }).find("3 entries for a 3 x 2 matrix"),
            std::string::npos);
  p.input = {1, 2, {1, std::nan("")}};
  EXPECT_NE(error_of([&] { c.set_projection(p); }).find("outside"), std::string::npos);
  p.input = {1, 2, {1, 2e6}};
  EXPECT_NE(error_of([&] { c.set_projection(p); }).find("outside"), std::string::npos);
  EXPECT_TRUE(c.projection().empty());  // nothing half set
}

TEST(Projection, NcpRoundTripIsBitIdentical) {
  Projection p = small_projection();
  p.input.values[1] = 0.1 + 0.2;  // needs all 17 digits
  const Circuit c = tw_with(p);
  const auto text = format_ncp(c);
  EXPECT_NE(text.find("projection input 3 2\n"), std::string::npos);
  const Circuit back = parse_ncp(text, "p.ncp");
  EXPECT_EQ(back.projection(), c.projection());
  EXPECT_EQ(back.parameters(), c.parameters());
  EXPECT_EQ(format_ncp(back), text);
}

TEST(Projection, NcpErrorsNameFileAndLine) {
  const std::string head = format_ncp(load_circuit("tw"));
  const int first = static_cast<int>(std::count(head.begin(), head.end(), '\n')) + 1;
  const auto error = [&](const std::string& tail) {
    return error_of([&] { parse_ncp(head + tail, "c.ncp"); });
  };
  EXPECT_EQ(error("projection input 2 2\n1 2\n"),
            fmt::format("c.ncp:{}: projection input: 1 of its 2 rows are missing", first + 1));
  EXPECT_EQ(error("projection input 2 2\n1 2\nneuron X inter\n"),
            fmt::format("c.ncp:{}: projection input: 1 of its 2 rows are missing before 'neuron'",
                        first + 2));
  EXPECT_EQ(error("projection input 1 2\n1 2 3\n"),
            fmt::format("c.ncp:{}: projection input: row 1 has 3 numbers, expected 2", first + 1));
  EXPECT_EQ(error("projection output 1 1\n1e7\n"),
            fmt::format("c.ncp:{}: projection output: entry 10000000 is outside [-1000000, "
                        "1000000]",
                        first + 1));
  EXPECT_NE(error("projection input 0 2\n").find("ROWS COLS"), std::string::npos);
  EXPECT_NE(error("projection sideways 1 1\n1\n").find("input|output"), std::string::npos);
  EXPECT_NE(error("projection input 1 1\n1\nprojection input 1 1\n1\n").find("given twice"),
            std::string::npos);
}

TEST(Projection, TheReleasesBnnBringsItsProjectionFileAlong) {
  const Circuit c = load_circuit(test::reference("halfcheetah_tw_optimized.bnn").string());
  const auto& p = c.projection();
  EXPECT_EQ(p.input.rows, 17);
  EXPECT_EQ(p.input.cols, 2);
  EXPECT_EQ(p.output.rows, 2);
  EXPECT_EQ(p.output.cols, 6);
  EXPECT_EQ(p.input.at(0, 0), -3.6470038953200667);
  EXPECT_EQ(p.output.at(1, 5), -0.71488623129202788);
  // Without the file beside it, the same circuit has none.
  test::TempDir dir;
  std::filesystem::copy_file(test::reference("halfcheetah_tw_optimized.bnn"), dir / "h.bnn");
  EXPECT_TRUE(load_circuit((dir / "h.bnn").string()).projection().empty());
}

TEST(Projection, SavingABnnWritesTheProjectionBesideIt) {
  test::TempDir dir;
  const Circuit c = tw_with(small_projection());
  save_circuit(c, dir / "c.bnn");
  EXPECT_TRUE(std::filesystem::exists(dir / "c.projection"));
  EXPECT_EQ(load_circuit((dir / "c.bnn").string()).projection(), c.projection());
  test::write_file(dir / "bad.bnn", format_bnn(c));
  test::write_file(dir / "bad.projection", "w_in 2 2\n1 2\n");
  EXPECT_EQ(error_of([&] { load_circuit((dir / "bad.bnn").string()); }),
            (dir / "bad.projection").string() + ":2: w_in: 1 of its 2 rows are missing");
  test::write_file(dir / "bad.projection", "weights 1 1\n1\n");
  EXPECT_NE(error_of([&] { load_circuit((dir / "bad.bnn").string()); }).find("bad.projection:1:"),
            std::string::npos);
}

TEST(Projection, InterfaceMapsThroughBothMatrices) {
  SensoryChannel projected;  // (obs @ input)[1] on neurons 0 / 1
  projected.observation = 1;
  projected.projected = true;
  projected.positive = 0;
  projected.negative = 1;
  projected.lower = -10;
  projected.upper = 10;
  SensoryChannel direct;  // obs[2] on neuron 2
  direct.observation = 2;
  direct.positive = 2;
  direct.upper = 1;
  const MotorChannel out0{0, 3, -1, -1, 1};  // one-sided: output 0 = act(v3)
  const MotorChannel out1{1, 4, 5, -2, 2};   // output 1 = 2 act(v4) - 2 act(v5)
  const Projection p = small_projection();
  const Interface io({projected, direct}, {out0, out1}, {}, 3, 3, p);
  const std::vector<double> obs{1.0, 2.0, 0.5};
  const double x = 1.0 * -1.0 + 2.0 * 0.25 + 0.5 * 3.0;  // 1.0
  std::vector<double> clamp(3);
  io.encode(obs, clamp);
  EXPECT_DOUBLE_EQ(clamp[0], -70 + 50 * x / 10);
  EXPECT_DOUBLE_EQ(clamp[1], -70);
  EXPECT_DOUBLE_EQ(clamp[2], -70 + 50 * 0.5);
  // act(v) = (v + 60) / 40 clamped: v3 -40 -> 0.5; v4 -20 -> 1; v5 -50 -> 0.25.
  const std::vector<double> potentials{0, 0, 0, -40, -20, -50};
  const double y0 = 0.5, y1 = 2 * 1.0 - 2 * 0.25;
  std::vector<double> action(3);
  io.decode(potentials, action);
  for (int a = 0; a < 3; ++a)
    EXPECT_DOUBLE_EQ(action[a], y0 * p.output.at(0, a) + y1 * p.output.at(1, a)) << a;
  // Shapes must fit the vectors, and channels the matrices.
  EXPECT_THROW(Interface({projected}, {out0}, {}, 4, 3, p), Error);  // 3 rows, 4 observations
  EXPECT_THROW(Interface({projected}, {out0}, {}, 3, 2, p), Error);  // 3 columns, 2 actions
  SensoryChannel too_far = projected;
  too_far.observation = 2;
  EXPECT_THROW(Interface({too_far}, {out0}, {}, 3, 3, p), Error);
  const MotorChannel no_row{2, 3, -1, -1, 1};
  EXPECT_THROW(Interface({direct}, {no_row}, {}, 3, 3, p), Error);
}

// Mountain car with both maps: x through a 2 x 1 input projection, the action through 1 x 1.
std::string projected_mountain_car() {
  std::string text = builtin_task_text("mountaincar-gym");
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace("observation = 0  # position", "projected = 0");
  replace("action = 0", "projected = 0");
  replace("[objective]", "[projection]\ninputs = 1\noutputs = 1\n\n[objective]");
  return text;
}

Task projected_task(std::vector<std::string> extra = {}) {
  return parse_task(projected_mountain_car(), "projected.toml", test::small_settings(extra));
}

TEST(ProjectedTask, ReadsTheProjectionTable) {
  const Task t = projected_task();
  EXPECT_EQ(t.projection.inputs, 1);
  EXPECT_EQ(t.projection.outputs, 1);
  EXPECT_TRUE(t.sensory[0].projected);
  EXPECT_FALSE(t.sensory[1].projected);
  EXPECT_TRUE(t.motor[0].projected);
  EXPECT_EQ(t.search.projection_std, 1.0);
  EXPECT_EQ(t.search.projection_initial_std, 1.0);
}

TEST(ProjectedTask, InconsistentChannelsAreRefused) {
  std::string text = projected_mountain_car();
  const auto error = [](const std::string& toml) {
    return error_of([&] { parse_task(toml, "t.toml"); });
  };
  std::string both = text;
  both.replace(both.find("projected = 0"), 13, "projected = 0\nobservation = 0");
  EXPECT_NE(error(both).find("give one of them"), std::string::npos);
  std::string beyond = text;
  beyond.replace(beyond.find("inputs = 1"), 10, "inputs = 0");
  EXPECT_NE(error(beyond).find("reads projected input 0, but [projection] has inputs = 0"),
            std::string::npos);
  std::string direct = text;
  direct.replace(direct.rfind("projected = 0"), 13, "action = 0");
  EXPECT_NE(error(direct).find("use 'projected = OUTPUT'"), std::string::npos);
}

TEST(ProjectedTask, TheCircuitMustCarryAProjectionOfTheTasksShape) {
  const Task task = projected_task();
  const auto env = make_environment(task.environment);
  EXPECT_NE(error_of([&] { make_interface(task, load_circuit("tw"), env->sizes()); })
                .find("maps through a projection (input 2 x 1, output 1 x 1) that the circuit "
                      "does not have"),
            std::string::npos);
  Projection wrong;
  wrong.input = {2, 2, {1, 2, 3, 4}};
  wrong.output = {1, 1, {1}};
  EXPECT_NE(error_of([&] {
              make_interface(task, tw_with(wrong), env->sizes());
            }).find("the input projection must be 2 x 1, the circuit's is 2 x 2"),
            std::string::npos);
  const Task plain = load_task("mountaincar-gym");
  EXPECT_NE(error_of([&] {
              make_interface(plain, tw_with(wrong), env->sizes());
            }).find("maps its channels directly"),
            std::string::npos);
  const Circuit zero = with_task_projection(task, load_circuit("tw"), env->sizes());
  EXPECT_EQ(zero.projection().input, (Matrix{2, 1, {0, 0}}));
  EXPECT_EQ(zero.projection().output, (Matrix{1, 1, {0}}));
  EXPECT_NO_THROW(make_interface(task, zero, env->sizes()));
}

std::vector<double> projection_part(const std::vector<double>& theta, std::size_t from) {
  return {theta.begin() + static_cast<long>(from), theta.end()};
}

// search.md: initial entries N(0, 1); every iteration N(0, 1) added to every entry, and the
// old entries back when the candidate is rejected.
TEST(ProjectedTask, TheTrainerDrawsAndPerturbsEveryEntry) {
  const Task task = projected_task();
  const Circuit tw = load_circuit("tw");
  const std::size_t from = tw.parameter_count();
  RandomSearchAgent agent(task, tw, {}, 3, 0);
  const auto& s = agent.state();
  ASSERT_EQ(s.theta.size(), from + 3);
  for (const double v : projection_part(s.theta, from)) EXPECT_NE(v, 0.0);
  int accepted = 0, rejected = 0;
  double squares = 0;
  for (int i = 0; i < 60; ++i) {
    const auto theta = s.theta;
    const auto before = projection_part(theta, from);
    agent.iterate();
    const auto after = projection_part(s.theta, from);
    if (s.theta != theta) {  // accepted: every entry moved
      ++accepted;
      for (std::size_t e = 0; e < after.size(); ++e) {
        EXPECT_NE(after[e], before[e]) << i;
        squares += (after[e] - before[e]) * (after[e] - before[e]);
      }
    } else {  // rejected: none moved
      ++rejected;
      EXPECT_EQ(after, before) << i;
    }
  }
  EXPECT_GT(accepted, 0);
  EXPECT_GT(rejected, 0);
  const double rms = std::sqrt(squares / (3.0 * accepted));
  EXPECT_GT(rms, 0.3);  // N(0, 1) steps, not tiny ones (a loose bound: few samples)
  EXPECT_LT(rms, 3.0);
}

TEST(ProjectedTask, AProjectionTheCircuitBringsIsTrainedFromItsValues) {
  const Task task = projected_task({"search.projection_std=0"});
  Projection given;
  given.input = {2, 1, {0.75, -0.5}};
  given.output = {1, 1, {1.5}};
  RandomSearchAgent agent(task, tw_with(given), {}, 3, 0);
  for (int i = 0; i < 5; ++i) agent.iterate();
  EXPECT_EQ(agent.circuit().projection(), given);  // kept, and frozen by projection_std = 0
}

TEST(ProjectedTask, TrainingImprovesTheObjective) {
  RandomSearchAgent agent(projected_task(), load_circuit("tw"), {}, 5, 0);
  const double start = agent.state().objective;
  double best = start;
  for (int i = 0; i < 60; ++i) {
    agent.iterate();
    best = std::max(best, agent.state().objective);
  }
  EXPECT_GT(best, start);
}

// A resumed run continues with the projection its checkpoints hold, to the same bits.
TEST(ProjectedTask, ResumingGivesTheUninterruptedRun) {
  const Task task = projected_task();
  test::TempDir dir;
  TrainOptions o;
  o.agents = 2;
  o.iterations = 40;
  o.seed = 5;
  const auto straight = train(task, load_circuit("tw"), o);
  o.out_dir = dir / "run";
  std::atomic<bool> stop{false};
  o.stop = &stop;
  const auto first = train(task, load_circuit("tw"), o, [&](const Progress& p) {
    if (p.iteration >= 20) stop = true;
  });
  ASSERT_TRUE(first.interrupted);
  o.stop = nullptr;
  o.resume = true;
  const auto resumed = train(task, load_circuit("tw"), o);
  for (int a = 0; a < 2; ++a) {
    EXPECT_EQ(resumed.agents[a].policy.circuit().parameters(),
              straight.agents[a].policy.circuit().parameters());
    EXPECT_EQ(resumed.agents[a].policy.circuit().projection().input.rows, 2);
  }
  const Circuit best = load_circuit((dir / "run" / "best.ncp").string());
  EXPECT_EQ(best.projection(), resumed.agents[resumed.best_agent].policy.circuit().projection());
}

// The release's HalfCheetah circuit with its projection (tasks.md): it runs the cheetah
// forward, the same seed gives the same return, and the reference solver agrees.
TEST(HalfCheetahTask, TheReleasesCircuitRunsForward) {
  const Task task = load_task("halfcheetah");
  const Circuit circuit = load_circuit(test::reference("halfcheetah_tw_optimized.bnn").string());
  const Evaluator evaluator(task, circuit);
  const auto seeds = episode_seeds(1, 4);
  const auto results = evaluator.episodes(seeds);
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    EXPECT_EQ(results[i].steps, 1000);
    EXPECT_GT(results[i].environment_return, 2500) << i;  // measured: 3064 +- 38 over 100
    EXPECT_EQ(results[i].environment_return, evaluator.episode(seeds[i]).environment_return);
  }
  // float64 engine against the scalar reference solver: the chaotic body amplifies the last
  // bits, so the same episode agrees in return only approximately (measured: 16 to 38 apart,
  // of about 3000, on these four seeds).
  const Task exact =
      load_task("halfcheetah", std::vector<std::string>{"model.precision=\"float64\""});
  const Evaluator reference(exact, circuit);
  for (const auto seed : seeds) {
    const double gap = reference.reference_episode(seed).environment_return -
                       reference.episode(seed).environment_return;
    RecordProperty("gap" + std::to_string(seed % 1000), std::to_string(gap));
    EXPECT_NEAR(gap, 0.0, 100.0);
  }
}

TEST(HalfCheetahTask, ShortTrainingFromTheUntrainedCircuitImproves) {
  const Task task = load_task(
      "halfcheetah",
      std::vector<std::string>{"horizon=100", "objective.rollouts=4", "objective.filter=2",
                               "search.eval_interval=10", "search.eval_episodes=2"});
  RandomSearchAgent agent(task, load_circuit("tw"), {}, 2, 0);
  EXPECT_EQ(agent.circuit().projection().input.rows, 17);
  EXPECT_EQ(agent.circuit().projection().output.cols, 6);
  const double start = agent.state().objective;
  double best = start;
  for (int i = 0; i < 30; ++i) {
    agent.iterate();
    best = std::max(best, agent.state().objective);
  }
  EXPECT_GT(best, start);
}

}  // namespace
}  // namespace ncp
