// `ncp reproduce` and `ncp plot` end to end, checking that every picture is a decodable
// PNG/SVG/GIF and every table has its columns.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "ncp/report.hpp"
#include "ncp/task.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

namespace fs = std::filesystem;

using test::slurp;

std::uint32_t big_endian(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = v << 8 | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

// Signature, IHDR first with a sane size, chunks that chain up to IEND at the very end.
void expect_png(const fs::path& path) {
  SCOPED_TRACE(path.string());
  const auto bytes = slurp(path);
  ASSERT_GT(bytes.size(), 33u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  const auto width = big_endian(bytes, 16), height = big_endian(bytes, 20);
  EXPECT_GE(width, 200u);
  EXPECT_GE(height, 200u);
  EXPECT_LE(width, 4000u);
  std::size_t at = 8;
  std::string last;
  while (at + 12 <= bytes.size()) {
    last = bytes.substr(at + 4, 4);
    at += 12 + big_endian(bytes, at);
  }
  EXPECT_EQ(last, "IEND");
  EXPECT_EQ(at, bytes.size());
}

bool has_python() {
  return std::system("/usr/bin/python3 -c 1 >/dev/null 2>&1") == 0;
}

// Well-formed XML whose root is <svg> (parsed by Python's expat when present).
void expect_svg(const fs::path& path) {
  SCOPED_TRACE(path.string());
  const auto text = slurp(path);
  EXPECT_THAT(text, HasSubstr("<svg"));
  EXPECT_THAT(text, HasSubstr("</svg>"));
  if (has_python()) {
    const auto command =
        "/usr/bin/python3 -c \"import sys, xml.etree.ElementTree as E; "
        "r = E.parse(sys.argv[1]).getroot(); sys.exit(0 if r.tag.endswith('svg') "
        "else 1)\" '" +
        path.string() + "'";
    EXPECT_EQ(std::system(command.c_str()), 0) << "not well-formed SVG";
  }
}

void expect_gif(const fs::path& path, int min_frames) {
  SCOPED_TRACE(path.string());
  const auto bytes = slurp(path);
  ASSERT_GT(bytes.size(), 13u);
  EXPECT_EQ(bytes.substr(0, 6), "GIF89a");
  const int width = static_cast<unsigned char>(bytes[6]) | static_cast<unsigned char>(bytes[7])
                                                               << 8;
  EXPECT_EQ(width, 640);
  EXPECT_EQ(bytes.back(), '\x3b');  // the trailer
  int frames = 0;                   // graphic control extensions, one per frame
  for (std::size_t i = 0; i + 1 < bytes.size(); ++i)
    if (bytes[i] == '\x21' && bytes[i + 1] == '\xf9') ++frames;
  EXPECT_GE(frames, min_frames);
}

void expect_csv_header(const fs::path& path, const std::string& header_start, int min_rows) {
  SCOPED_TRACE(path.string());
  const auto text = slurp(path);
  EXPECT_EQ(text.substr(0, header_start.size()), header_start);
  int rows = 0;
  for (char c : text) rows += c == '\n';
  EXPECT_GE(rows - 1, min_rows);
}

// A figure is its PNG and SVG, with the gnuplot script beside them (to redraw it); gnuplot's
// log stays beside them only when it said something (a warning), never empty.
void expect_figure(const fs::path& stem) {
  expect_png(fs::path(stem).concat(".png"));
  expect_svg(fs::path(stem).concat(".svg"));
  EXPECT_TRUE(fs::is_regular_file(fs::path(stem).concat(".gp"))) << stem;
  const auto log = fs::path(stem).concat(".log");
  if (fs::exists(log)) {
    EXPECT_GT(fs::file_size(log), 0u) << log;
  }
}

bool has_gnuplot() {
  return !report::Tools::find().gnuplot.empty();
}

TEST(CliPlot, DrawsUserFigures) {
  if (!has_gnuplot()) GTEST_SKIP() << "gnuplot-nox is not installed";
  test::TempDir dir;
  const auto circuit = test::reference("mountaincar_gym_tw_optimized.bnn").string();
  auto r = test::run_cli("plot wiring " + circuit + " --out " + (dir / "w").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_figure(dir / "w");
  expect_csv_header(dir / "w.csv", "source,target,kind,weight,sigma\n", 28);

  r = test::run_cli("trace mountaincar-gym --circuit " + circuit + " --seed 3 --out " +
                    (dir / "trace.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_cli("plot activity mountaincar-gym --circuit " + circuit + " --trace " +
                    (dir / "trace.csv").string() + " --out " + (dir / "a").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_figure(dir / "a");
  expect_figure(dir / "a-time-constants");
  expect_csv_header(dir / "a.csv", "step,obs0,obs1,action0,PVD,PLM,AVA", 50);

  r = test::run_cli("plot episode mountaincar-gym --circuit " + circuit + " --trace " +
                    (dir / "trace.csv").string() + " --frames 12 --out " + (dir / "e").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_gif(dir / "e.gif", 10);

  // The cheetah, with the release's circuit and its projection (read beside the .bnn).
  r = test::run_cli("plot episode halfcheetah --circuit " +
                    test::reference("halfcheetah_tw_optimized.bnn").string() +
                    " --frames 12 --out " + (dir / "cheetah").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_gif(dir / "cheetah.gif", 10);

  // A trace recorded with another circuit is refused with a clear message.
  r = test::run_cli("plot activity parking --trace " + (dir / "trace.csv").string() + " --out " +
                    (dir / "x").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("another circuit"));
  r = test::run_cli("plot curves " + dir.path().string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("not a run directory"));
}

TEST(CliReproduce, TinyBudgetProducesEveryPictureAndTable) {
  test::TempDir dir;
  const auto out = dir / "report";
  const auto r = test::run_cli("reproduce --quick --tiny --out " + out.string());
  // --quick and --tiny exclude each other: the parse error names them.
  EXPECT_NE(r.exit_code, 0);
  const auto ok = test::run_cli("reproduce --tiny --threads 2 --out " + out.string());
  ASSERT_EQ(ok.exit_code, 0) << ok.out << ok.err;
  const auto html = slurp(out / "report.html");
  EXPECT_EQ(html.substr(0, 15), "<!DOCTYPE html>");
  EXPECT_THAT(html, HasSubstr("</html>"));
  EXPECT_THAT(html, HasSubstr("Table 2"));
  expect_csv_header(out / "table2.csv", "task,agents,iterations,success_rate,final_mean", 1);
  EXPECT_THAT(slurp(out / "table2.json"), HasSubstr("\"paper\""));

  const auto builtin = builtin_task_names();
  int tasks = 0;
  for (const auto& task : report::paper_tasks()) {
    if (std::find(builtin.begin(), builtin.end(), task) == builtin.end()) {
      EXPECT_THAT(ok.out, HasSubstr("task '" + task + "' skipped"));
      continue;
    }
    ++tasks;
    SCOPED_TRACE(task);
    EXPECT_THAT(html, HasSubstr("id=\"" + task + "\""));
    const auto t = out / task;
    expect_csv_header(t / "curves.csv", "iteration,median,min,max,agent0,agent1\n", 2);
    expect_csv_header(t / "best/trace.csv", "step,obs0,", 1);
    expect_csv_header(t / "best/activity.csv", "step,obs0,", 1);
    expect_csv_header(t / "best/time-constants.csv",
                      "neuron,role,cm,conductance_min,conductance_max,tau_min,tau_max\n", 11);
    expect_csv_header(t / "best/wiring.csv", "source,target,kind,weight,sigma\n", 28);
    if (!has_gnuplot()) continue;
    for (const auto* stem : {"curves", "best/activity", "best/time-constants", "best/wiring"})
      expect_figure(t / stem);
    expect_gif(t / "best/episode.gif", 2);
    if (!report::Tools::find().ffmpeg.empty()) {
      const auto mp4 = slurp(t / "best/episode.mp4");
      ASSERT_GT(mp4.size(), 12u);
      EXPECT_EQ(mp4.substr(4, 4), "ftyp");
    }
  }
  EXPECT_GT(tasks, 0);
  if (std::find(builtin.begin(), builtin.end(), "mountaincar-gym") != builtin.end()) {
    expect_csv_header(out / "filter-study/mountaincar-gym.csv", "k,run,final_return\n", 4);
    if (has_gnuplot()) expect_figure(out / "filter-study/mountaincar-gym");
  }
  if (has_gnuplot()) {
    // Every picture inline: curves, activity, time constants, wiring, animation per task.
    std::size_t images = 0;
    for (auto at = html.find("src=\"data:image/"); at != std::string::npos;
         at = html.find("src=\"data:image/", at + 1))
      ++images;
    EXPECT_GE(images, static_cast<std::size_t>(5 * tasks));
  } else {
    EXPECT_THAT(ok.out, HasSubstr("gnuplot-nox"));
  }
}

}  // namespace
}  // namespace ncp

namespace ncp {
namespace {

// Without gnuplot and ffmpeg on PATH the report and every data file are still written, and
// the output names the package to install.
TEST(CliReproduce, WithoutToolsWritesTheDataAndSaysWhatToInstall) {
  test::TempDir dir;
  const std::string saved = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (dir / "no-tools").c_str(), 1);
  const auto r = test::run_cli("reproduce --tiny --tasks parking --no-filter-study --out " +
                               (dir / "out").string());
  ::setenv("PATH", saved.c_str(), 1);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("install the Debian package gnuplot-nox"));
  const auto html = slurp(dir / "out/report.html");
  EXPECT_THAT(html, HasSubstr("gnuplot-nox"));
  EXPECT_THAT(html, HasSubstr("ffmpeg"));
  expect_csv_header(dir / "out/parking/best/activity.csv", "step,obs0,", 1);
  expect_csv_header(dir / "out/parking/curves.csv", "iteration,median,min,max", 1);
  EXPECT_FALSE(fs::exists(dir / "out/parking/best/activity.png"));
}

}  // namespace
}  // namespace ncp
