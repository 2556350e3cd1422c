// Baseline networks (network.hpp): specs, steps of an mlp and an lstm against values worked out
// by hand, the layout and names of the flat parameter vector, and network files, including every
// kind of malformed file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ncp/error.hpp"
#include "ncp/files.hpp"
#include "ncp/network.hpp"
#include "test_support.hpp"

using nlohmann::json;
using ::testing::AllOf;
using ::testing::DoubleNear;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;

namespace ncp {
namespace {

using test::error_of;

constexpr double kTolerance = 1e-14;

double sigmoid(double x) {
  return 1 / (1 + std::exp(-x));
}

Network make(std::string_view spec, int inputs, int outputs, const std::vector<double>& p) {
  Network network(parse_network_spec(spec), inputs, outputs);
  network.set_parameters(p);
  return network;
}

std::size_t count(std::string_view spec, int inputs, int outputs) {
  return Network(parse_network_spec(spec), inputs, outputs).parameter_count();
}

// ---- specs ----

TEST(NetworkSpec, ParsesTheAcceptedForms) {
  EXPECT_EQ(parse_network_spec("mlp"), (NetworkSpec{NetworkKind::mlp, {}}));
  EXPECT_EQ(parse_network_spec("mlp:8"), (NetworkSpec{NetworkKind::mlp, {8}}));
  EXPECT_EQ(parse_network_spec("mlp:32,32"), (NetworkSpec{NetworkKind::mlp, {32, 32}}));
  EXPECT_EQ(parse_network_spec("mlp:1,4096,7"), (NetworkSpec{NetworkKind::mlp, {1, 4096, 7}}));
  EXPECT_EQ(parse_network_spec("lstm:8"), (NetworkSpec{NetworkKind::lstm, {8}}));
}

TEST(NetworkSpec, ToStringIsTheInverse) {
  for (const char* text : {"mlp", "mlp:8", "mlp:32,32", "mlp:1,2,3", "lstm:8", "lstm:4096"}) {
    const NetworkSpec spec = parse_network_spec(text);
    EXPECT_EQ(to_string(spec), text);
    EXPECT_EQ(parse_network_spec(to_string(spec)), spec);
  }
}

TEST(NetworkSpec, RefusesOtherTextsQuotingThemAndTheAcceptedForms) {
  for (const char* text :
       {"",         "rnn:8",  "MLP",      "mlp:",    "mlp:8,",          "mlp:,8",
        "mlp:8,,8", "mlp: 8", "mlp:8 ",   " mlp",    "mlp:0",           "mlp:4097",
        "mlp:-1",   "mlp:+8", "mlp:8.5",  "mlp:1e3", "mlp:99999999999", "mlp:8:8",
        "lstm",     "lstm:",  "lstm:8,8", "lstm:0"}) {
    const auto message = error_of([&] { parse_network_spec(text); });
    std::string quoted = "'";  // (not "'" + text: GCC 12 warns falsely about its memcpy)
    quoted.append(text).push_back('\'');
    EXPECT_THAT(message, HasSubstr(quoted));
    EXPECT_THAT(message, HasSubstr("accepted: mlp"));
  }
  EXPECT_THAT(error_of([] { parse_network_spec("lstm:8,8"); }), HasSubstr("exactly one size"));
  EXPECT_THAT(error_of([] { parse_network_spec("gru:8"); }), HasSubstr("unknown kind 'gru'"));
}

// ---- shapes, counts and names ----

TEST(NetworkShape, ConstructorRefusesBadSizesAndSpecs) {
  const auto of = [](NetworkSpec spec, int inputs, int outputs) {
    return error_of([&] { Network network(spec, inputs, outputs); });
  };
  EXPECT_THAT(of({}, 0, 1), HasSubstr("inputs = 0"));
  EXPECT_THAT(of({}, 4097, 1), HasSubstr("inputs = 4097"));
  EXPECT_THAT(of({}, 1, 0), HasSubstr("outputs = 0"));
  EXPECT_THAT(of({}, 1, -5), HasSubstr("outputs = -5"));
  EXPECT_THAT(of({NetworkKind::mlp, {3, 0}}, 1, 1), HasSubstr("hidden size 0"));
  EXPECT_THAT(of({NetworkKind::mlp, {4097}}, 1, 1), HasSubstr("hidden size 4097"));
  EXPECT_THAT(of({NetworkKind::lstm, {}}, 1, 1), HasSubstr("exactly one hidden size"));
  EXPECT_THAT(of({NetworkKind::lstm, {4, 4}}, 1, 1), HasSubstr("exactly one hidden size"));
  EXPECT_EQ(of({}, 4096, 1), "no error");
  EXPECT_EQ(of({}, 1, 4096), "no error");
}

TEST(NetworkShape, NewNetworksHaveZeroWeights) {
  const Network network(parse_network_spec("mlp:3"), 2, 2);
  for (const double v : network.parameters()) EXPECT_EQ(v, 0.0);
}

TEST(NetworkShape, ParameterCountMatchesTheFormulas) {
  // mlp: every layer units x (fan_in + 1); lstm: 4H(I+H) + 4H + O*H + O.
  EXPECT_EQ(count("mlp", 3, 2), 2u * 3 + 2);
  EXPECT_EQ(count("mlp:8", 3, 2), (8u * 3 + 8) + (2u * 8 + 2));
  EXPECT_EQ(count("mlp:32,32", 5, 3), (32u * 5 + 32) + (32u * 32 + 32) + (3u * 32 + 3));
  EXPECT_EQ(count("mlp:4,3,2", 1, 1), (4u * 1 + 4) + (3u * 4 + 3) + (2u * 3 + 2) + (1u * 2 + 1));
  EXPECT_EQ(count("lstm:8", 3, 2), 4u * 8 * (3 + 8) + 4 * 8 + 2 * 8 + 2);
  EXPECT_EQ(count("lstm:1", 1, 1), 4u * 1 * (1 + 1) + 4 * 1 + 1 * 1 + 1);
}

TEST(NetworkShape, ActivationCountIsTheHiddenUnits) {
  EXPECT_EQ(Network(parse_network_spec("mlp"), 3, 2).activation_count(), 0);
  EXPECT_EQ(Network(parse_network_spec("mlp:3,2"), 3, 2).activation_count(), 5);
  EXPECT_EQ(Network(parse_network_spec("lstm:8"), 3, 2).activation_count(), 16);  // h, c
}

TEST(NetworkShape, MlpParameterNamesCoverEveryBlock) {
  const Network n(parse_network_spec("mlp:8,4"), 3, 2);
  // layer1: 8x3 + 8 (0..31); layer2: 4x8 + 4 (32..67); out: 2x4 + 2 (68..77).
  ASSERT_EQ(n.parameter_count(), 78u);
  EXPECT_EQ(n.parameter_name(0), "layer1.w[0,0]");
  EXPECT_EQ(n.parameter_name(1), "layer1.w[0,1]");
  EXPECT_EQ(n.parameter_name(3), "layer1.w[1,0]");
  EXPECT_EQ(n.parameter_name(23), "layer1.w[7,2]");
  EXPECT_EQ(n.parameter_name(24), "layer1.b[0]");
  EXPECT_EQ(n.parameter_name(31), "layer1.b[7]");
  EXPECT_EQ(n.parameter_name(32), "layer2.w[0,0]");
  EXPECT_EQ(n.parameter_name(63), "layer2.w[3,7]");
  EXPECT_EQ(n.parameter_name(64), "layer2.b[0]");
  EXPECT_EQ(n.parameter_name(67), "layer2.b[3]");
  EXPECT_EQ(n.parameter_name(68), "out.w[0,0]");
  EXPECT_EQ(n.parameter_name(75), "out.w[1,3]");
  EXPECT_EQ(n.parameter_name(76), "out.b[0]");
  EXPECT_EQ(n.parameter_name(77), "out.b[1]");
  EXPECT_THAT(error_of([&] { n.parameter_name(78); }), HasSubstr("78"));
  const Network linear(parse_network_spec("mlp"), 2, 3);
  EXPECT_EQ(linear.parameter_name(0), "out.w[0,0]");
  EXPECT_EQ(linear.parameter_name(5), "out.w[2,1]");
  EXPECT_EQ(linear.parameter_name(6), "out.b[0]");
  EXPECT_EQ(linear.parameter_name(8), "out.b[2]");
}

TEST(NetworkShape, LstmParameterNamesCoverEveryBlock) {
  const Network n(parse_network_spec("lstm:8"), 3, 2);
  // W: 32 x 11 (0..351); b: 32 (352..383); out.w: 2 x 8 (384..399); out.b: 2 (400, 401).
  ASSERT_EQ(n.parameter_count(), 402u);
  EXPECT_EQ(n.parameter_name(0), "lstm.w[0,0]");
  EXPECT_EQ(n.parameter_name(11), "lstm.w[1,0]");
  EXPECT_EQ(n.parameter_name(351), "lstm.w[31,10]");
  EXPECT_EQ(n.parameter_name(352), "lstm.b[0]");
  EXPECT_EQ(n.parameter_name(383), "lstm.b[31]");
  EXPECT_EQ(n.parameter_name(384), "out.w[0,0]");
  EXPECT_EQ(n.parameter_name(399), "out.w[1,7]");
  EXPECT_EQ(n.parameter_name(400), "out.b[0]");
  EXPECT_EQ(n.parameter_name(401), "out.b[1]");
  EXPECT_THAT(error_of([&] { n.parameter_name(402); }), HasSubstr("out of range"));
}

// ---- set_parameters ----

TEST(NetworkParameters, SetParametersRefusesAWrongSize) {
  Network n(parse_network_spec("mlp:2"), 2, 1);  // 9 parameters
  EXPECT_THAT(error_of([&] { n.set_parameters(std::vector<double>(8, 0.5)); }),
              HasSubstr("8 parameters given, but it has 9"));
  EXPECT_THAT(error_of([&] { n.set_parameters(std::vector<double>(10, 0.5)); }),
              HasSubstr("10 parameters given, but it has 9"));
}

TEST(NetworkParameters, SetParametersRefusesValuesOutOfBoundsNamingThem) {
  Network n(parse_network_spec("mlp:2"), 2, 1);
  std::vector<double> p(9, 0.5);
  p[4] = 100.5;  // layer1.b[0]
  EXPECT_THAT(error_of([&] { n.set_parameters(p); }),
              AllOf(HasSubstr("parameters[4] (layer1.b[0]) = 100.5"), HasSubstr("[-100, 100]")));
  p[4] = 0.5;
  p[6] = -1e6;  // out.w[0,0]
  EXPECT_THAT(error_of([&] { n.set_parameters(p); }), HasSubstr("(out.w[0,0]) = -1000000"));
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    p[6] = bad;
    EXPECT_THAT(error_of([&] { n.set_parameters(p); }),
                AllOf(HasSubstr("(out.w[0,0])"), HasSubstr("not finite")));
  }
  // Refused vectors left the weights as they were; the bounds themselves are allowed.
  for (const double v : n.parameters()) EXPECT_EQ(v, 0.0);
  p[6] = kNetworkWeightBounds.lower;
  p[8] = kNetworkWeightBounds.upper;
  n.set_parameters(p);
  EXPECT_EQ(n.parameters()[6], -100.0);
  EXPECT_EQ(n.parameters()[8], 100.0);
}

// ---- steps ----

TEST(NetworkMlp, StepMatchesHandComputedValues) {
  // layer1: W = [[0.5, -0.25], [1.5, 0.75]], b = [0.1, -0.2]; out: W = [[2, -1]], b = [0.3].
  const Network n = make("mlp:2", 2, 1, {0.5, -0.25, 1.5, 0.75, 0.1, -0.2, 2, -1, 0.3});
  NetworkRunner runner(n);
  const std::vector<double> x{0.8, -0.6};
  std::vector<double> y(1);
  runner.step(x, y);
  const double a0 = std::tanh(0.5 * 0.8 + -0.25 * -0.6 + 0.1);
  const double a1 = std::tanh(1.5 * 0.8 + 0.75 * -0.6 + -0.2);
  EXPECT_NEAR(y[0], 2 * a0 + -1 * a1 + 0.3, kTolerance);
  EXPECT_THAT(runner.activations(),
              ElementsAre(DoubleNear(a0, kTolerance), DoubleNear(a1, kTolerance)));
  // No state: the same input gives the same output.
  const double first = y[0];
  runner.step(x, y);
  EXPECT_EQ(y[0], first);
}

TEST(NetworkMlp, HiddenLayersFeedEachOther) {
  // layer1: w 0.7, b 0.1; layer2: w -1.3, b 0.2; out: w 0.9, b -0.05.
  const Network n = make("mlp:1,1", 1, 1, {0.7, 0.1, -1.3, 0.2, 0.9, -0.05});
  NetworkRunner runner(n);
  std::vector<double> y(1);
  runner.step(std::vector<double>{0.4}, y);
  const double a1 = std::tanh(0.7 * 0.4 + 0.1);
  const double a2 = std::tanh(-1.3 * a1 + 0.2);
  EXPECT_NEAR(y[0], 0.9 * a2 + -0.05, kTolerance);
  EXPECT_THAT(runner.activations(),
              ElementsAre(DoubleNear(a1, kTolerance), DoubleNear(a2, kTolerance)));
}

TEST(NetworkMlp, WithoutHiddenLayersIsLinear) {
  // W = [[1, 2], [3, -4]], b = [0.5, -0.5]: exact in binary, so the outputs are too.
  const Network n = make("mlp", 2, 2, {1, 2, 3, -4, 0.5, -0.5});
  NetworkRunner runner(n);
  std::vector<double> y(2);
  runner.step(std::vector<double>{0.25, -0.75}, y);
  EXPECT_EQ(y[0], 1 * 0.25 + 2 * -0.75 + 0.5);
  EXPECT_EQ(y[1], 3 * 0.25 + -4 * -0.75 + -0.5);
  EXPECT_THAT(runner.activations(), IsEmpty());
}

TEST(NetworkMlp, StepRefusesSpansOfTheWrongSize) {
  const Network n(parse_network_spec("mlp:2"), 2, 1);
  NetworkRunner runner(n);
  std::vector<double> y(1), y2(2);
  EXPECT_THAT(error_of([&] { runner.step(std::vector<double>{1}, y); }),
              HasSubstr("takes 2 inputs and gives 1 outputs, not 1 and 1"));
  EXPECT_THAT(error_of([&] {
                runner.step(std::vector<double>{1, 2}, y2);
              }),
              HasSubstr("not 2 and 2"));
}

TEST(NetworkLstm, TwoStepsMatchHandComputedValuesAndResetStartsOver) {
  // One unit, one input, one output. W rows (gates i, f, g, o) over [x, h]; then b; then out.
  const Network n = make("lstm:1", 1, 1,
                         {0.5, -0.4, 0.3, 0.8, -0.6, 1.1, 0.9, 0.2,  // W
                          0.1, 0.6, -0.2, 0.05,                      // b
                          1.5, -0.3});                               // out.w, out.b
  NetworkRunner runner(n);
  std::vector<double> y(1);
  runner.step(std::vector<double>{0.7}, y);
  // Step 1 from h = c = 0.
  const double i1 = sigmoid(0.5 * 0.7 + -0.4 * 0 + 0.1), f1 = sigmoid(0.3 * 0.7 + 0.8 * 0 + 0.6);
  const double g1 = std::tanh(-0.6 * 0.7 + 1.1 * 0 - 0.2), o1 = sigmoid(0.9 * 0.7 + 0.2 * 0 + 0.05);
  const double c1 = f1 * 0 + i1 * g1, h1 = o1 * std::tanh(c1);
  EXPECT_NEAR(y[0], 1.5 * h1 - 0.3, kTolerance);
  EXPECT_THAT(runner.activations(),
              ElementsAre(DoubleNear(h1, kTolerance), DoubleNear(c1, kTolerance)));
  const double first = y[0];
  // Step 2 reads step 1's h and c.
  runner.step(std::vector<double>{-0.5}, y);
  const double i2 = sigmoid(0.5 * -0.5 + -0.4 * h1 + 0.1);
  const double f2 = sigmoid(0.3 * -0.5 + 0.8 * h1 + 0.6);
  const double g2 = std::tanh(-0.6 * -0.5 + 1.1 * h1 - 0.2);
  const double o2 = sigmoid(0.9 * -0.5 + 0.2 * h1 + 0.05);
  const double c2 = f2 * c1 + i2 * g2, h2 = o2 * std::tanh(c2);
  EXPECT_NEAR(y[0], 1.5 * h2 - 0.3, kTolerance);
  EXPECT_THAT(runner.activations(),
              ElementsAre(DoubleNear(h2, kTolerance), DoubleNear(c2, kTolerance)));
  runner.reset();
  EXPECT_THAT(runner.activations(), ElementsAre(0.0, 0.0));
  runner.step(std::vector<double>{0.7}, y);
  EXPECT_EQ(y[0], first);
}

// The documented equations with the layout spelled out by index, for any size.
std::vector<double> reference_lstm_step(const std::vector<double>& p, std::size_t in,
                                        std::size_t hn, std::size_t out,
                                        const std::vector<double>& x, std::vector<double>& h,
                                        std::vector<double>& c) {
  const std::size_t cols = in + hn, b = 4 * hn * cols, w_out = b + 4 * hn, b_out = w_out + out * hn;
  const auto gate = [&](std::size_t row) {
    double s = p[b + row];
    for (std::size_t k = 0; k < in; ++k) s += p[row * cols + k] * x[k];
    for (std::size_t k = 0; k < hn; ++k) s += p[row * cols + in + k] * h[k];
    return s;
  };
  std::vector<double> h_next(hn);
  for (std::size_t j = 0; j < hn; ++j) {
    const double i = sigmoid(gate(j)), f = sigmoid(gate(hn + j));
    const double g = std::tanh(gate(2 * hn + j)), o = sigmoid(gate(3 * hn + j));
    c[j] = f * c[j] + i * g;
    h_next[j] = o * std::tanh(c[j]);
  }
  h = h_next;
  std::vector<double> y(out);
  for (std::size_t r = 0; r < out; ++r) {
    y[r] = p[b_out + r];
    for (std::size_t k = 0; k < hn; ++k) y[r] += p[w_out + r * hn + k] * h[k];
  }
  return y;
}

TEST(NetworkLstm, SeveralUnitsFollowTheDocumentedLayout) {
  Network n(parse_network_spec("lstm:3"), 2, 2);
  std::vector<double> p(n.parameter_count());
  for (std::size_t k = 0; k < p.size(); ++k)
    p[k] = 0.8 * std::sin(1.7 * static_cast<double>(k) + 0.2);
  n.set_parameters(p);
  NetworkRunner runner(n);
  std::vector<double> h(3, 0.0), c(3, 0.0), y(2);
  for (const auto& x : {std::vector<double>{0.3, -0.9}, std::vector<double>{-1.2, 0.4},
                        std::vector<double>{0.0, 2.0}}) {
    runner.step(x, y);
    const auto expected = reference_lstm_step(p, 2, 3, 2, x, h, c);
    EXPECT_THAT(y, ElementsAre(DoubleNear(expected[0], 1e-12), DoubleNear(expected[1], 1e-12)));
    for (std::size_t j = 0; j < 3; ++j) {
      EXPECT_NEAR(runner.activations()[j], h[j], 1e-12);
      EXPECT_NEAR(runner.activations()[3 + j], c[j], 1e-12);
    }
  }
}

// ---- files ----

// The example of docs/network-format.md.
constexpr std::string_view kExampleText = R"({
  "format": "ncp-network",
  "version": 1,
  "kind": "mlp",
  "hidden": [2],
  "inputs": 1,
  "outputs": 1,
  "parameters": [0.5, -1.25, 0.1, 0.0, 2.0, -0.5, 0.25],
  "comment": "y = 2 tanh(0.5 x + 0.1) - 0.5 tanh(-1.25 x) + 0.25"
}
)";

Network example() {
  return make("mlp:2", 1, 1, {0.5, -1.25, 0.1, 0.0, 2.0, -0.5, 0.25});
}

TEST(NetworkFile, TextIsTheDocumentedExample) {
  EXPECT_EQ(network_text(example(), "y = 2 tanh(0.5 x + 0.1) - 0.5 tanh(-1.25 x) + 0.25"),
            kExampleText);
  EXPECT_THAT(network_text(example()), Not(HasSubstr("comment")));
  const Network back = parse_network(kExampleText, "example.json");
  NetworkRunner runner(back);
  std::vector<double> y(1);
  runner.step(std::vector<double>{0.6}, y);
  EXPECT_NEAR(y[0], 2 * std::tanh(0.5 * 0.6 + 0.1) - 0.5 * std::tanh(-1.25 * 0.6) + 0.25,
              kTolerance);
}

void expect_same_network(const Network& a, const Network& b) {
  EXPECT_EQ(a.spec(), b.spec());
  EXPECT_EQ(a.inputs(), b.inputs());
  EXPECT_EQ(a.outputs(), b.outputs());
  ASSERT_EQ(a.parameter_count(), b.parameter_count());
  for (std::size_t i = 0; i < a.parameter_count(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.parameters()[i]),
              std::bit_cast<std::uint64_t>(b.parameters()[i]))
        << a.parameter_name(i);
}

TEST(NetworkFile, SaveAndLoadRoundTripBitExactly) {
  test::TempDir dir;
  const double tricky[] = {0.1 + 0.2,    1.0 / 3, -7.25e-5, 5e-324, -0.0,
                           2.0 / 3 * 99, 1e-300,  100,      -100,   std::nextafter(1.0, 2.0)};
  for (const char* spec : {"mlp", "mlp:3,2", "lstm:2"}) {
    Network n(parse_network_spec(spec), 2, 3);
    std::vector<double> p(n.parameter_count());
    for (std::size_t i = 0; i < p.size(); ++i)
      p[i] = tricky[i % std::size(tricky)] / static_cast<double>(1 + i / std::size(tricky));
    n.set_parameters(p);
    const auto path = dir / (std::string(spec) + ".json");
    save_network(n, path, "a comment with \"quotes\",\na newline and µ");
    expect_same_network(load_network(path), n);
    EXPECT_TRUE(is_network_text(test::slurp(path)));
  }
}

TEST(NetworkFile, LoadNamesTheFileOfAnyProblem) {
  test::TempDir dir;
  const auto missing = dir / "missing.json";
  EXPECT_THAT(error_of([&] { load_network(missing); }), HasSubstr(missing.string()));
  const auto bad = dir / "bad.json";
  test::write_file(bad, R"({"format": "ncp-network", "version": 3})");
  EXPECT_THAT(error_of([&] { load_network(bad); }),
              HasSubstr(bad.string() + ": unsupported \"version\" 3"));
  // Sparse: no 64 MiB written, and still refused before anything is read.
  const auto huge = dir / "huge.json";
  test::write_file(huge, "{");
  std::filesystem::resize_file(huge, kMaxTextFileBytes + 1);
  EXPECT_THAT(error_of([&] { load_network(huge); }),
              AllOf(HasSubstr(huge.string()), HasSubstr("limit")));
}

TEST(NetworkFile, IsNetworkTextLooksAtTheFirstCharacter) {
  EXPECT_TRUE(is_network_text("{"));
  EXPECT_TRUE(is_network_text(" \n\t\r{\"format\""));
  EXPECT_TRUE(is_network_text(kExampleText));
  EXPECT_FALSE(is_network_text(""));
  EXPECT_FALSE(is_network_text("  \n"));
  EXPECT_FALSE(is_network_text("ncp-circuit 1\n"));
  EXPECT_FALSE(is_network_text("# {\n"));
  EXPECT_FALSE(is_network_text("[{}]"));
}

// The error of parsing the example with one change.
std::string error_with(const std::function<void(json&)>& change) {
  json j = json::parse(kExampleText);
  change(j);
  return error_of([&] { parse_network(j.dump(), "bad.json"); });
}

std::string error_of_text(const std::string& text) {
  return error_of([&] { parse_network(text, "bad.json"); });
}

TEST(NetworkFile, RefusesAWrongFormatOrVersion) {
  EXPECT_THAT(error_with([](json& j) { j.erase("format"); }),
              HasSubstr("bad.json: missing \"format\""));
  EXPECT_THAT(error_with([](json& j) { j["format"] = "ncp-circuit"; }),
              HasSubstr("bad.json: \"format\" is \"ncp-circuit\""));
  EXPECT_THAT(error_with([](json& j) { j["format"] = 1; }), HasSubstr("bad.json: \"format\""));
  EXPECT_THAT(error_with([](json& j) { j.erase("version"); }),
              HasSubstr("bad.json: missing \"version\""));
  EXPECT_THAT(error_with([](json& j) { j["version"] = 2; }),
              HasSubstr("bad.json: unsupported \"version\" 2"));
  EXPECT_THAT(error_with([](json& j) { j["version"] = "1"; }),
              HasSubstr("bad.json: unsupported \"version\" \"1\""));
  EXPECT_THAT(error_with([](json& j) { j["version"] = 1.5; }),
              HasSubstr("bad.json: unsupported \"version\" 1.5"));
}

TEST(NetworkFile, RefusesUnknownKeysAndABadComment) {
  EXPECT_THAT(error_with([](json& j) { j["weights"] = json::array(); }),
              HasSubstr("bad.json: unknown key \"weights\""));
  EXPECT_THAT(error_with([](json& j) { j["comment"] = 5; }),
              HasSubstr("bad.json: \"comment\" is 5"));
}

TEST(NetworkFile, RefusesABadKindOrHidden) {
  EXPECT_THAT(error_with([](json& j) { j.erase("kind"); }),
              HasSubstr("bad.json: missing \"kind\""));
  EXPECT_THAT(error_with([](json& j) { j["kind"] = "rnn"; }),
              HasSubstr("bad.json: \"kind\" is \"rnn\""));
  EXPECT_THAT(error_with([](json& j) { j["kind"] = json::array(); }),
              HasSubstr("bad.json: \"kind\" is an array"));
  EXPECT_THAT(error_with([](json& j) { j.erase("hidden"); }),
              HasSubstr("bad.json: missing \"hidden\""));
  EXPECT_THAT(error_with([](json& j) { j["hidden"] = 2; }),
              HasSubstr("bad.json: \"hidden\" is 2: it must be a list of integers in [1, 4096]"));
  for (const json& bad : {json(0), json(4097), json(2.5), json(-1), json(true), json("2")})
    EXPECT_THAT(error_with([&](json& j) {
                  j["hidden"] = json::array({2, bad});
                }),
                HasSubstr("bad.json: \"hidden\"[1] is " + bad.dump()));
  EXPECT_THAT(error_with([](json& j) {
                j["kind"] = "lstm";
                j["hidden"] = json::array({2, 2});
              }),
              HasSubstr("bad.json: \"hidden\" has 2 sizes: an lstm has exactly one"));
  EXPECT_THAT(error_with([](json& j) {
                j["kind"] = "lstm";
                j["hidden"] = json::array();
              }),
              HasSubstr("bad.json: \"hidden\" has 0 sizes"));
}

TEST(NetworkFile, RefusesBadInputsOrOutputs) {
  for (const char* key : {"inputs", "outputs"}) {
    EXPECT_THAT(error_with([&](json& j) { j.erase(key); }),
                HasSubstr("bad.json: missing \"" + std::string(key) + "\""));
    for (const json& bad : {json(0), json(4097), json(-3), json(1.5), json("1"), json(nullptr)})
      EXPECT_THAT(error_with([&](json& j) { j[key] = bad; }),
                  HasSubstr("bad.json: \"" + std::string(key) + "\" is " + bad.dump() +
                            ": it must be an integer in [1, 4096]"));
  }
}

TEST(NetworkFile, RefusesAWrongParameterCountSayingBothNumbers) {
  EXPECT_THAT(error_with([](json& j) { j["parameters"].erase(0); }),
              HasSubstr("bad.json: \"parameters\" has 6 values, but mlp:2 with 1 inputs and 1 "
                        "outputs has 7 parameters"));
  EXPECT_THAT(error_with([](json& j) { j["inputs"] = 2; }),
              HasSubstr("has 7 values, but mlp:2 with 2 inputs and 1 outputs has 9 parameters"));
  // A small file cannot ask for a huge network: the count is checked before anything is made.
  EXPECT_THAT(error_with([](json& j) {
                j["hidden"] = json::array({4096, 4096, 4096, 4096});
              }),
              HasSubstr("has 7 values, but mlp:4096,4096,4096,4096"));
  EXPECT_THAT(error_with([](json& j) { j.erase("parameters"); }),
              HasSubstr("bad.json: missing \"parameters\""));
  EXPECT_THAT(error_with([](json& j) { j["parameters"] = json::object(); }),
              HasSubstr("bad.json: \"parameters\" is an object"));
}

TEST(NetworkFile, RefusesBadParameterValuesNamingThem) {
  EXPECT_THAT(error_with([](json& j) { j["parameters"][2] = "x"; }),
              HasSubstr("bad.json: parameters[2] is \"x\": it must be a number"));
  EXPECT_THAT(error_with([](json& j) { j["parameters"][2] = nullptr; }),
              HasSubstr("bad.json: parameters[2] is null"));
  EXPECT_THAT(error_with([](json& j) { j["parameters"][2] = json::array({1}); }),
              HasSubstr("bad.json: parameters[2] is an array"));
  EXPECT_THAT(
      error_with([](json& j) { j["parameters"][3] = 150; }),
      HasSubstr("bad.json: parameters[3] (layer1.b[1]) = 150 is outside the weight bounds"));
  EXPECT_THAT(error_with([](json& j) { j["parameters"][6] = -100.25; }),
              HasSubstr("bad.json: parameters[6] (out.b[0]) = -100.25"));
  // Beyond a double's range: nlohmann refuses it while parsing.
  std::string text(kExampleText);
  text.replace(text.find("0.25]"), 4, "1e999");
  EXPECT_THAT(error_of_text(text), HasSubstr("bad.json: not valid JSON"));
}

TEST(NetworkFile, RefusesWhatIsNotJsonGivingTheBytePosition) {
  const std::string text(kExampleText);
  EXPECT_THAT(error_of_text(text.substr(0, 40)), HasSubstr("bad.json: not valid JSON (at byte"));
  EXPECT_THAT(error_of_text(""), HasSubstr("bad.json: not valid JSON (at byte 1)"));
  EXPECT_THAT(error_of_text("{\"format\": \"ncp-network\",}"), HasSubstr("(at byte 26)"));
  EXPECT_THAT(error_of_text("ncp-circuit 1\n"), HasSubstr("bad.json: not valid JSON"));
  EXPECT_THAT(error_of_text(std::string("{\"format\": \"\xff\"}")), HasSubstr("not valid JSON"));
  EXPECT_THAT(error_of_text("[1, 2]"),
              HasSubstr("bad.json: the file is an array, not a JSON object"));
  EXPECT_THAT(error_of_text("42"), HasSubstr("bad.json: the file is 42"));
}

TEST(NetworkFile, NeverCrashesOnDeepNestingOrGarbage) {
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  EXPECT_THAT(error_of_text(deep), HasSubstr("bad.json: the file is an array"));
  std::string nested(kExampleText);
  nested.replace(nested.find("[0.5"), 1, std::string(100000, '[') + "[");
  EXPECT_THAT(error_of_text(nested), HasSubstr("bad.json: not valid JSON"));  // unbalanced
  const std::string balanced = std::string(R"({"format": "ncp-network", "version": 1, "kind": )") +
                               std::string(100000, '[') + std::string(100000, ']') + "}";
  EXPECT_THAT(error_of_text(balanced), HasSubstr("bad.json: \"kind\" is an array"));
  std::string garbage;
  for (int i = 0; i < 4096; ++i) garbage += static_cast<char>((i * 37 + 11) % 256);
  EXPECT_THAT(error_of_text(garbage), HasSubstr("bad.json: "));
  EXPECT_THAT(error_of_text("{" + garbage), HasSubstr("bad.json: "));
}

}  // namespace
}  // namespace ncp
