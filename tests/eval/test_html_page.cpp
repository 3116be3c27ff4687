// eval/html_page.h and eval/run_report.h without a browser: escaping, base64, the Markdown the project writes, the
// page's frame, and a run folder that has only some of its files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "eval/html_page.h"
#include "eval/run_report.h"
#include "tests/train/temp_dir.h"

namespace affctx::eval {
namespace {

namespace fs = std::filesystem;
using train::TempDir;
using train::write_text;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(HtmlPage, EscapesAndEncodes) {
  EXPECT_EQ(html_escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
  // RFC 4648's test vectors.
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\xff\x00\x10", 3)), "/wAQ");
  EXPECT_EQ(inline_image("foo", "image/png", "a \"b\""), "<img alt=\"a &quot;b&quot;\" src=\"data:image/png;base64,Zm9v\">");
}

TEST(HtmlPage, MarkdownTablesHeadingsAndListsAsTheProjectWritesThem) {
  const std::string html = markdown_to_html(
      "### Seen <categories>\n\n| object | Perc | note |\n|---|---:|---|\n| knife | 2/2 | a \\| b |\n"
      "| cup & mug | 0/2 | `x` **y** |\n\n- one\n- two\n\nplain text\ngoes on\n");
  EXPECT_TRUE(contains(html, "<h5>Seen &lt;categories&gt;</h5>")) << html;  // below the page's own <h2>
  EXPECT_TRUE(contains(html, "<th>object</th><th class=\"num\">Perc</th><th>note</th>")) << html;
  EXPECT_TRUE(contains(html, "<td>knife</td><td class=\"num\">2/2</td><td>a | b</td>")) << html;
  EXPECT_TRUE(contains(html, "<td>cup &amp; mug</td>")) << html;
  EXPECT_TRUE(contains(html, "<code>x</code> <strong>y</strong>")) << html;
  EXPECT_TRUE(contains(html, "<ul>\n<li>one</li>\n<li>two</li>\n</ul>")) << html;
  EXPECT_TRUE(contains(html, "<p>plain text goes on</p>")) << html;
  EXPECT_FALSE(contains(html, "|---")) << "the alignment row is not a row";
}

TEST(HtmlPage, APageHasItsSectionsInOrderWithANavigation) {
  HtmlPage page("run <1>", "made today");
  page.add_section("first", "First", "<p>a</p>");
  page.add_section("second", "Second & last", "<p>b</p>");
  const std::string text = page.text();
  EXPECT_EQ(text.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_TRUE(contains(text, "<title>run &lt;1&gt;</title>"));
  EXPECT_TRUE(contains(text, "<a href=\"#first\">First</a><a href=\"#second\">Second &amp; last</a>"));
  EXPECT_LT(text.find("id=\"first\""), text.find("id=\"second\""));
  EXPECT_FALSE(contains(text, "http://")) << "nothing from the network";
  EXPECT_FALSE(contains(text, "https://"));
}

TEST(RunReport, AFolderWithOnlyAConfigSaysWhatIsMissing) {
  TempDir dir;
  write_text(dir / "run/config.yaml", "model:\n  attention: true\n");
  RunReportInput input;
  input.run_dir = dir / "run";
  const std::string html = run_report_html(input);
  EXPECT_TRUE(contains(html, "config.yaml (2 lines")) << html;
  EXPECT_TRUE(contains(html, "No run.json")) << html;
  EXPECT_TRUE(contains(html, "No loss log")) << html;
  EXPECT_TRUE(contains(html, "Not evaluated yet")) << html;
  EXPECT_TRUE(contains(html, "No gallery")) << html;
  // A corrupt file the run has is an error naming it, not a quiet gap.
  write_text(dir / "run/run.json", "{\"status\": ");
  try {
    run_report_html(input);
    ADD_FAILURE() << "did not throw";
  } catch (const std::exception& e) {
    EXPECT_TRUE(contains(e.what(), "run.json")) << e.what();
  }
  input.run_dir = dir / "nowhere";
  EXPECT_THROW(run_report_html(input), std::runtime_error);
}

TEST(RunReport, TheRunsFactsComeFromRunJson) {
  TempDir dir;
  write_text(dir / "run/run.json",
             R"({"format": "affctx-run-1", "status": "finished", "iterations": 40, "total_iterations": 40,
                 "seconds": 125.2, "images_per_second": 3.25, "ranks": 2, "threads_per_rank": 1,
                 "machine": {"cpu": "AMD EPYC <test>", "cores": 2, "memory_gib": 23.4}})");
  RunReportInput input;
  input.run_dir = dir / "run";
  const std::string html = run_report_html(input);
  EXPECT_TRUE(contains(html, "<td>status</td><td>finished</td>")) << html;
  EXPECT_TRUE(contains(html, "<td>iterations</td><td>40 of 40</td>"));
  EXPECT_TRUE(contains(html, "<td>wall time</td><td>02:05 (125 s)</td>")) << html;
  EXPECT_TRUE(contains(html, "<td>ranks</td><td>2 x 1 thread(s)</td>"));
  EXPECT_TRUE(contains(html, "AMD EPYC &lt;test&gt;"));
  EXPECT_TRUE(contains(html, "<td>memory</td><td>23.40 GiB</td>")) << html;
}

}  // namespace
}  // namespace affctx::eval
