// `ncp view` as a program: a page that needs nothing from the network, and for each kind of
// bad input one line naming the file, a nonzero exit and no page (docs/viewer.md). The page in
// a real browser is tests/browser/test_viewer.py.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_support.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace ncp {
namespace {

namespace fs = std::filesystem;

using test::slurp;

// The fails-cleanly contract of item 5: exit 1, one line naming `file`, no page written.
void expect_refused(const test::CommandResult& r, const std::string& file, const fs::path& page,
                    const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(r.err.starts_with("ncp: error: ")) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr(file));
  EXPECT_FALSE(fs::exists(page)) << "a page was written";
  // Nor a temporary beside it.
  for (const auto& entry : fs::directory_iterator(page.parent_path()))
    EXPECT_THAT(entry.path().filename().string(), Not(HasSubstr("page.html"))) << entry.path();
}

std::string view(const std::string& args, const fs::path& page) {
  return "view " + args + " --out " + page.string();
}

TEST(CliView, WritesOnePageThatFetchesNothing) {
  test::TempDir dir;
  const auto page = dir / "page.html";
  const auto r = test::run_cli(view("mountaincar-gym --circuit trained --seed 2", page));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr(page.string()));
  const auto html = slurp(page);
  EXPECT_TRUE(html.starts_with("<!DOCTYPE html>"));
  EXPECT_THAT(html, HasSubstr("</html>"));
  EXPECT_THAT(html, HasSubstr("window.ncpView"));
  EXPECT_THAT(html, HasSubstr("\"MountainCarContinuous-v0\""));
  // No reference to anything outside the page, and no URL at all: scripts, styles and data are
  // inline (the page's content security policy forbids fetching anyway).
  for (const char* reference :
       {"http://", "https://", "src=\"http", "href=\"http", "url(", "@import", "src=\"//"})
    EXPECT_THAT(html, Not(HasSubstr(reference))) << reference;
  EXPECT_THAT(html, HasSubstr("default-src 'none'"));
  // Every marker of the template was filled.
  EXPECT_THAT(html, Not(HasSubstr("@NCP_")));

  // The same page from the episode's trace: the data is the trace's.
  const auto trace = dir / "trace.csv";
  ASSERT_EQ(
      test::run_cli("trace mountaincar-gym --circuit trained --seed 2 --out " + trace.string())
          .exit_code,
      0);
  const auto from_trace = dir / "from-trace.html";
  const auto t = test::run_cli(
      view("mountaincar-gym --circuit trained --trace " + trace.string(), from_trace));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const auto other = slurp(from_trace);
  const auto data = [](const std::string& text) {
    const auto begin = text.find("\"potentials\":");
    return text.substr(begin, text.find("\"rewards\"", begin) - begin);
  };
  EXPECT_EQ(data(html), data(other));
}

// A network policy's page: the episode and its hidden units (an lstm's cells too) in place of
// the potentials, no wiring; the page from its trace holds the same data. What a network
// cannot have is refused: an analysis, a circuit's trace.
TEST(CliView, DrawsANetworkPolicysEpisodeAndItsHiddenUnits) {
  test::TempDir dir;
  ASSERT_EQ(test::run_cli("train parking --policy lstm:3 --agents 1 --iterations 2 --seed 3 "
                          "--out " +
                          (dir / "run").string())
                .exit_code,
            0);
  const auto network = (dir / "run" / "best.json").string();
  EXPECT_TRUE(fs::exists(dir / "run" / "view.html")) << "ncp train writes a network's page too";
  const auto page = dir / "page.html";
  const auto r = test::run_cli(view("parking --circuit " + network + " --seed 2", page));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto html = slurp(page);
  EXPECT_THAT(html, HasSubstr("\"kind\":\"network\""));
  EXPECT_THAT(html, HasSubstr("lstm:3 (104 weights)"));
  for (const char* unit : {"\"unit0\"", "\"unit2\"", "\"cell0\"", "\"cell2\""})
    EXPECT_THAT(html, HasSubstr(unit));
  EXPECT_THAT(html, HasSubstr("-> input 0"));
  EXPECT_THAT(html, Not(HasSubstr("\"cell3\"")));

  const auto trace = dir / "trace.csv";
  ASSERT_EQ(
      test::run_cli("trace parking --circuit " + network + " --seed 2 --out " + trace.string())
          .exit_code,
      0);
  const auto from_trace = dir / "from-trace.html";
  ASSERT_EQ(
      test::run_cli(view("parking --circuit " + network + " --trace " + trace.string(), from_trace))
          .exit_code,
      0);
  const auto data = [](const std::string& text) {
    const auto begin = text.find("\"potentials\":");
    return text.substr(begin, text.find("\"rewards\"", begin) - begin);
  };
  EXPECT_EQ(data(html), data(slurp(from_trace)));

  fs::create_directory(dir / "refused");  // expect_refused looks for any page.html there
  const auto refused = dir.path() / "refused" / "page.html";
  test::write_file(dir / "analysis.json", "{}");
  expect_refused(test::run_cli(view("parking --circuit " + network + " --analysis " +
                                        (dir / "analysis.json").string(),
                                    refused)),
                 network, refused, "an analysis of a network");
  const auto circuit_trace = dir / "circuit-trace.csv";
  ASSERT_EQ(
      test::run_cli("trace parking --circuit trained --out " + circuit_trace.string()).exit_code,
      0);
  expect_refused(
      test::run_cli(
          view("parking --circuit " + network + " --trace " + circuit_trace.string(), refused)),
      circuit_trace.string(), refused, "a circuit's trace");
}

TEST(CliView, RefusesBadInputWithOneLineAndNoPage) {
  test::TempDir dir;
  const auto page = dir / "page.html";
  const auto trace = dir / "mountaincar.csv";
  ASSERT_EQ(
      test::run_cli("trace mountaincar-gym --circuit trained --out " + trace.string()).exit_code,
      0);

  // A trace of another circuit (parking's has 13 neurons, other names).
  expect_refused(test::run_cli(view("parking --trace " + trace.string(), page)), trace.string(),
                 page, "another circuit");
  EXPECT_THAT(test::run_cli(view("parking --trace " + trace.string(), page)).err,
              HasSubstr("another circuit"));
  // The same neurons on a task with other observations.
  expect_refused(
      test::run_cli(view("invpend-roboschool --circuit tw --trace " + trace.string(), page)),
      trace.string(), page, "another task");

  // A truncated trace: the last line cut in the middle.
  const auto text = slurp(trace);
  const auto truncated = dir / "truncated.csv";
  test::write_file(truncated, text.substr(0, text.size() - 25));
  auto r =
      test::run_cli(view("mountaincar-gym --circuit trained --trace " + truncated.string(), page));
  expect_refused(r, truncated.string() + ":", page, "truncated trace");
  const auto malformed = dir / "malformed.csv";
  test::write_file(malformed, "step,obs0\n1,2\n");
  expect_refused(test::run_cli(view("mountaincar-gym --trace " + malformed.string(), page)),
                 malformed.string() + ":1", page, "malformed trace");

  // A missing circuit.
  const auto missing = (dir / "no-such-circuit.ncp").string();
  expect_refused(test::run_cli(view("mountaincar-gym --circuit " + missing, page)), missing, page,
                 "missing circuit");
}

TEST(CliView, RefusesAMalformedAnalysis) {
  test::TempDir dir;
  const auto page = dir / "page.html";
  const std::string good_head =
      R"({"task": "mountaincar-gym", "circuit": "trained", "episodes": 4, "seed": 1,
          "baseline": {"mean": 90.5, "std": 1.5},)";
  const auto analysis = dir / "analysis.json";
  const auto run = [&](const std::string& text) {
    test::write_file(analysis, text);
    return test::run_cli(
        view("mountaincar-gym --circuit trained --seed 1 --analysis " + analysis.string(), page));
  };
  // A good one is accepted (and switches the toggle on).
  auto r = run(good_head + R"("neurons": [{"neuron": "AVA", "mean": 80, "std": 2, "change": -10.5}],
      "synapses": [{"source": "PLM", "target": "AVA", "kind": "inhibitory", "mean": 89,
                    "std": 1, "change": -1.5}]})");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(slurp(page), HasSubstr("\"importance\":{"));
  fs::remove(page);

  const std::pair<std::string, std::string> bad[] = {
      {"{\"task\": ", "not valid JSON"},
      {"[1, 2]", "not a JSON object"},
      {good_head + R"("neurons": []})", "'synapses' is missing"},
      {good_head + R"("neurons": [{"neuron": "AVA", "mean": "x", "std": 2, "change": 1}],
                      "synapses": []})",
       "'mean' must be a finite number"},
      {good_head + R"("neurons": [{"neuron": "NOPE", "mean": 1, "std": 2, "change": 1}],
                      "synapses": []})",
       "another circuit"},
      {good_head + R"("neurons": [], "synapses": [{"source": "PLM", "target": "AVA",
                      "kind": "excitatory", "mean": 1, "std": 1, "change": 1}]})",
       "another circuit"},
      {good_head + R"("neurons": [], "synapses": [{"source": "PLM", "target": "AVA",
                      "kind": "chemical", "mean": 1, "std": 1, "change": 1}]})",
       "'kind' must be"},
  };
  for (const auto& [text, message] : bad) {
    r = run(text);
    expect_refused(r, analysis.string(), page, message);
    EXPECT_THAT(r.err, HasSubstr(message == "not valid JSON" ? "parse error" : message));
  }
}

}  // namespace
}  // namespace ncp
