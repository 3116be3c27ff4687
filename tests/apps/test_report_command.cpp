// `affctx report` and the page `affctx eval` writes, opened in headless Chromium: the rendered DOM has a plot panel
// per training curve and per affordance's score histogram, the tables, the gallery's pictures, and the console no
// script error; a trials folder gets its tables and failure pictures; bad input is named.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "core/csv_file.h"
#include "tests/apps/headless_browser.h"
#include "tests/run_affctx.h"
#include "tests/train/temp_dir.h"
#include "tests/train/tiny_run.h"

namespace affctx::train {
namespace {

namespace fs = std::filesystem;
using testing::count_of;
using testing::render_page;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The DOM's plot panels, and how many of them hold a drawn line (an SVG path).
std::pair<int, int> panels_in(const std::string& dom) {
  int panels = 0, drawn = 0;
  const std::string mark = "<figure class=\"panel\">";
  for (size_t at = dom.find(mark); at != std::string::npos; at = dom.find(mark, at + mark.size())) {
    const size_t end = dom.find("</figure>", at);
    const std::string panel = dom.substr(at, end - at);
    if (!contains(panel, "<svg")) continue;
    ++panels;
    if (contains(panel, "<path")) ++drawn;
  }
  return {panels, drawn};
}

void require_browser() {
  ASSERT_FALSE(testing::headless_browser().empty())
      << "no headless Chromium on the PATH: scripts/test.sh installs Debian's chromium-headless-shell "
         "(apt-get install chromium-headless-shell)";
}

TEST(ReportCommand, TheBrowserCheckSeesAScriptError) {
  require_browser();
  TempDir dir;
  write_text(dir / "bad.html", "<html><body><p id=x>x</p><script>document.getElementById('x').textContent = "
                               "'changed'; notAFunction();</script></body></html>");
  const testing::RenderedPage page = render_page(dir / "bad.html", dir / "browser");
  ASSERT_TRUE(page.ran) << page.log;
  EXPECT_TRUE(contains(page.dom, ">changed<")) << "the DOM is the one the script left: " << page.dom;
  ASSERT_EQ(page.console_errors.size(), 1u) << page.log;
  EXPECT_TRUE(contains(page.console_errors[0], "notAFunction")) << page.console_errors[0];
}

TEST(ReportCommand, EvalWritesAPageWithEveryCurveTableAndPicture) {
  require_browser();
  TempDir dir;
  const fs::path run = train_tiny_run(dir / "run", 6);
  const testing::Outcome eval = testing::run_affctx("eval --run " + testing::quoted(run.string()));
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  EXPECT_TRUE(contains(eval.output, "report: " + (run / "report.html").string())) << eval.output;
  ASSERT_TRUE(fs::exists(run / "report.html"));

  // What the page must show, from the run's own files: a panel per loss-log column and the learning rate (and
  // images/s where run.json gives the batch), a histogram per affordance with a scored frame.
  const std::vector<CsvRow> loss = read_csv_rows(run / "loss.csv", "loss log");
  int expected_panels = static_cast<int>(loss.front().fields.size()) - 3 + 1 + (fs::exists(run / "run.json") ? 1 : 0);
  const std::vector<CsvRow> per_image = read_csv_rows(run / "eval/per_image.csv", "per-image scores");
  for (size_t c = 1; c < per_image.front().fields.size(); ++c) {
    if (per_image.front().fields[c].rfind("fmeasure_", 0) != 0) continue;
    bool scored = false;
    for (size_t r = 1; r < per_image.size(); ++r) scored = scored || !per_image[r].fields.at(c).empty();
    expected_panels += scored ? 1 : 0;
  }

  const testing::RenderedPage page = render_page(run / "report.html", dir / "browser");
  ASSERT_TRUE(page.ran) << page.log;
  EXPECT_TRUE(page.console_errors.empty()) << page.console_errors.front();
  const auto [panels, drawn] = panels_in(page.dom);
  EXPECT_EQ(panels, expected_panels) << page.dom.substr(0, 2000);
  EXPECT_EQ(drawn, panels) << "every panel holds a line";
  for (const char* section : {"id=\"run\"", "id=\"training\"", "id=\"evaluation\"", "id=\"gallery\""})
    EXPECT_TRUE(contains(page.dom, section)) << section;
  // The run's facts, the paper's affordance table with the run's row under it.
  EXPECT_GE(count_of(page.dom, "<table"), 2);
  EXPECT_TRUE(contains(page.dom, "AffContext (ours)"));
  EXPECT_TRUE(contains(page.dom, "<details><summary>config.yaml"));
  // The gallery: a picture per entry of gallery.json, inline.
  if (fs::exists(run / "eval/gallery.json")) {
    std::ifstream in(run / "eval/gallery.json");
    const nlohmann::json gallery = nlohmann::json::parse(in);
    EXPECT_EQ(count_of(page.dom, "<figure class=\"shot\"><img"), static_cast<int>(gallery["entries"].size()));
    EXPECT_GT(gallery["entries"].size(), 0u);
  }
  EXPECT_EQ(count_of(page.dom, "src=\"http"), 0) << "the page needs no network";

  // `affctx report` writes the same page elsewhere; a run without an evaluation gets a page that says so.
  const testing::Outcome again =
      testing::run_affctx("report " + testing::quoted(run.string()) + " --out " + testing::quoted((dir / "x.html").string()));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_TRUE(fs::exists(dir / "x.html"));
  fs::remove_all(run / "eval");
  const testing::Outcome bare = testing::run_affctx("report " + testing::quoted(run.string()));
  ASSERT_EQ(bare.exit_code, 0) << bare.output;
  const testing::RenderedPage plain = render_page(run / "report.html", dir / "browser2");
  EXPECT_TRUE(contains(plain.dom, "Not evaluated yet")) << plain.dom.substr(0, 2000);
  EXPECT_TRUE(plain.console_errors.empty());
}

TEST(ReportCommand, ATrialsFolderGetsItsTablesAndFailurePictures) {
  require_browser();
  TempDir dir;
  const fs::path trials = dir / "trials";
  const testing::Outcome run =
      testing::run_affctx("trials --ground-truth --scenario task --trials 1 --out " + testing::quoted(trials.string()));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(contains(run.output, "report: " + (trials / "report.html").string())) << run.output;
  const testing::Outcome report = testing::run_affctx("report --trials " + testing::quoted(trials.string()) +
                                                      " --out " + testing::quoted((dir / "trials.html").string()));
  ASSERT_EQ(report.exit_code, 0) << report.output;
  const testing::RenderedPage page = render_page(dir / "trials.html", dir / "browser");
  ASSERT_TRUE(page.ran) << page.log;
  EXPECT_TRUE(page.console_errors.empty());
  EXPECT_TRUE(contains(page.dom, "id=\"trials\""));
  EXPECT_FALSE(contains(page.dom, "id=\"training\"")) << "no run was given";
  // The task table and the failures table.
  EXPECT_GE(count_of(page.dom, "<table"), 2) << page.dom.substr(0, 3000);
  // One picture per (method, stage, kind) of failure in trials.jsonl.
  std::ifstream in(trials / "trials.jsonl");
  std::set<std::string> kinds;
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json r = nlohmann::json::parse(line);
    if (!r.value("failure", "").empty())
      kinds.insert(r.value("method", "") + "|" + r.value("failed_stage", "") + "|" + r.value("failure", ""));
  }
  EXPECT_EQ(count_of(page.dom, "<figure class=\"shot\"><img"), static_cast<int>(kinds.size()));
}

TEST(ReportCommand, BadInputIsNamed) {
  TempDir dir;
  const testing::Outcome none = testing::run_affctx("report");
  EXPECT_NE(none.exit_code, 0);
  EXPECT_TRUE(contains(none.output, "give a run folder")) << none.output;
  fs::create_directories(dir / "run/eval");
  write_text(dir / "run/eval/scores.json", "{ not json");
  const testing::Outcome corrupt = testing::run_affctx("report " + testing::quoted((dir / "run").string()));
  EXPECT_NE(corrupt.exit_code, 0);
  EXPECT_TRUE(contains(corrupt.output, "scores.json")) << corrupt.output;
  EXPECT_FALSE(fs::exists(dir / "run/report.html")) << "no half page";
  const testing::Outcome not_trials =
      testing::run_affctx("report --trials " + testing::quoted((dir / "run").string()));
  EXPECT_NE(not_trials.exit_code, 0);
  EXPECT_TRUE(contains(not_trials.output, "not a trials folder")) << not_trials.output;
}

}  // namespace
}  // namespace affctx::train
