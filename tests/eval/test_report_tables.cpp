// The evaluated-run directory (report.h) and its pictures (the overlays, the gallery's strips), the tables built
// from it (tables.h), and the `affctx wfb` and `affctx tables` commands on fixture runs written here.
#include <gtest/gtest.h>

#include "tests/run_affctx.h"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "eval/report.h"
#include "eval/tables.h"
#include "eval/wfb.h"

namespace affctx::eval {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("affctx_eval_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A 2-image run: both images have grasp; the second also cut. Ranked maps optional.
nlohmann::json write_fixture_run(const fs::path& dir, RunInfo info, bool ranked) {
  EvalReport report(dir, std::move(info), ReportOptions{false, 1, 1, 2, 0});
  for (int i = 0; i < 2; ++i) {
    EvalImage image;
    image.id = "saw_01_0000000" + std::to_string(i);
    image.gt_label = cv::Mat::zeros(30, 40, CV_8UC1);
    image.gt_label(cv::Rect(5, 5, 12, 10)).setTo(1);
    image.pred_label = cv::Mat::zeros(30, 40, CV_8UC1);
    image.pred_label(cv::Rect(5 + 2 * i, 5, 12, 10)).setTo(1);
    if (i == 1) {
      image.gt_label(cv::Rect(20, 8, 10, 6)).setTo(2);
      image.pred_label(cv::Rect(21, 8, 10, 6)).setTo(2);
    }
    if (ranked) {
      for (int a = 1; a <= kNumAffordances; ++a) {
        cv::Mat p = cv::Mat::zeros(30, 40, CV_32FC1);
        p.setTo(1.0f, image.pred_label == a);
        image.prob.push_back(p);
        cv::Mat r = cv::Mat::zeros(30, 40, CV_8UC1);
        r.setTo(1, image.gt_label == a);
        image.gt_rank.push_back(r);
      }
    }
    cv::Mat bgr(30, 40, CV_8UC3, cv::Scalar(40, 40, 40));
    report.add_image(image, bgr);
  }
  return report.finish({{"timing", {{"inference_seconds", 1.5}}}});
}

RunInfo info_for(const std::string& kind, bool attention, bool attribute) {
  RunInfo info;
  info.method = "AffContext";
  info.variant = {{"attention", attention}, {"attribute", attribute}, {"mask_loss", "softmax"}};
  info.data_kind = kind;
  info.split = "category";
  info.side = "test";
  return info;
}

TEST(EvalReport, WritesScoresCsvMarkdownAndOverlays) {
  const fs::path dir = fresh_dir("report");
  const nlohmann::json j = write_fixture_run(dir, info_for("synthetic", true, true), true);
  const nlohmann::json on_disk = nlohmann::json::parse(read_text(dir / "eval" / "scores.json"));
  EXPECT_EQ(j, on_disk);
  EXPECT_EQ(on_disk["data"]["kind"], "synthetic");
  EXPECT_EQ(on_disk["images"], 2);
  EXPECT_EQ(on_disk["fmeasure_images"]["grasp"], 2);
  EXPECT_EQ(on_disk["fmeasure_images"]["cut"], 1);
  EXPECT_TRUE(on_disk["fmeasure"]["scoop"].is_null());
  EXPECT_EQ(on_disk["timing"]["inference_seconds"], 1.5);
  EXPECT_TRUE(on_disk["timing"].contains("scoring_seconds"));
  ASSERT_TRUE(on_disk.contains("ranked"));
  // Image 0 is perfect on grasp; image 1 is shifted by 2 pixels.
  cv::Mat gt = cv::Mat::zeros(30, 40, CV_8UC1), pred = gt.clone();
  gt(cv::Rect(5, 5, 12, 10)).setTo(1);
  pred(cv::Rect(7, 5, 12, 10)).setTo(1);
  const double shifted = *weighted_fmeasure(pred, gt);
  EXPECT_NEAR(on_disk["fmeasure"]["grasp"].get<double>(), (1.0 + shifted) / 2, 1e-12);

  const std::string csv = read_text(dir / "eval" / "per_image.csv");
  std::istringstream lines(csv);
  std::string header, row0, row1;
  std::getline(lines, header);
  std::getline(lines, row0);
  std::getline(lines, row1);
  EXPECT_EQ(header.rfind("image,fmeasure_grasp,fmeasure_cut,", 0), 0u) << header;
  EXPECT_NE(header.find(",ranked_wrap_grasp"), std::string::npos);
  EXPECT_EQ(row0.rfind("saw_01_00000000,1,,", 0), 0u) << row0;  // perfect grasp, no cut
  EXPECT_EQ(std::count(row1.begin(), row1.end(), ','), 14);

  EXPECT_NE(read_text(dir / "eval" / "scores.md").find("synthetic, category split, test side"), std::string::npos);
  const cv::Mat overlay = cv::imread((dir / "eval" / "overlays" / "saw_01_00000000.png").string());
  ASSERT_FALSE(overlay.empty());
  EXPECT_EQ(overlay.cols, 80);
  EXPECT_EQ(overlay.rows, 30);
  const cv::Vec3b grasp = overlay.at<cv::Vec3b>(12, 10);  // half image grey 40, half red
  EXPECT_GT(grasp[2], 120);
  EXPECT_LT(grasp[0], 40);
  EXPECT_FALSE(fs::exists(dir / "eval" / "overlays" / "saw_01_00000001.png")) << "overlay_limit = 1";
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    EXPECT_NE(entry.path().extension(), ".tmp") << "a temporary was left behind";
  }
}

TEST(EvalReport, RejectsUnknownDataKind) {
  RunInfo info = info_for("imagenet", true, true);
  EXPECT_THROW(EvalReport(fresh_dir("bad_kind"), info), std::invalid_argument);
}

TEST(EvalReport, OverlayColoursAreThePapers) {
  const auto& c = affordance_colours_bgr();
  EXPECT_EQ(c[1], cv::Vec3b(0, 0, 255));    // grasp red
  EXPECT_EQ(c[3], cv::Vec3b(0, 255, 255));  // scoop yellow
  EXPECT_EQ(c[6], cv::Vec3b(0, 165, 255));  // support orange
  EXPECT_GT(c[7][0], c[4][0]);              // wrap-grasp blue, brighter than contain's dark blue
  EXPECT_EQ(c[4][1] + c[4][2], 0);
}

TEST(RenderStrip, ThreeCaptionedPanelsInThePapersColours) {
  const cv::Mat bgr(120, 160, CV_8UC3, cv::Scalar(40, 40, 40));
  cv::Mat gt = cv::Mat::zeros(120, 160, CV_8UC1), pred = gt.clone();
  gt(cv::Rect(80, 60, 40, 40)).setTo(1);    // grasp
  pred(cv::Rect(20, 60, 40, 40)).setTo(2);  // cut
  const cv::Mat strip = render_strip(bgr, pred, gt);
  ASSERT_EQ(strip.type(), CV_8UC3);
  EXPECT_EQ(strip.cols, 3 * 160) << "small frames are not enlarged";
  EXPECT_EQ(strip.rows, 120);
  // Half image, half the paper's colour: (40 + c + 1) / 2.
  const auto over_grey = [](const cv::Vec3b& c) {
    return cv::Vec3b((40 + c[0] + 1) / 2, (40 + c[1] + 1) / 2, (40 + c[2] + 1) / 2);
  };
  const cv::Vec3b grasp_over_grey = over_grey(affordance_colours_bgr()[1]);
  const cv::Vec3b cut_over_grey = over_grey(affordance_colours_bgr()[2]), grey(40, 40, 40);
  EXPECT_EQ(strip.at<cv::Vec3b>(80, 100), grey) << "input panel: the image";
  EXPECT_EQ(strip.at<cv::Vec3b>(80, 160 + 40), cut_over_grey) << "prediction panel, where pred is cut";
  EXPECT_EQ(strip.at<cv::Vec3b>(80, 160 + 100), grey) << "prediction panel, where only the gt has grasp";
  EXPECT_EQ(strip.at<cv::Vec3b>(80, 320 + 100), grasp_over_grey) << "ground-truth panel, where gt is grasp";
  EXPECT_EQ(strip.at<cv::Vec3b>(80, 320 + 40), grey) << "ground-truth panel, where only the prediction has cut";
  for (int panel = 0; panel < 3; ++panel) {
    double brightest = 0;
    cv::Mat channels;
    cv::extractChannel(strip(cv::Rect(panel * 160, 0, 80, 24)), channels, 0);
    cv::minMaxLoc(channels, nullptr, &brightest);
    EXPECT_GT(brightest, 200) << "panel " << panel << " has its white caption at the top left";
  }
  EXPECT_THROW(render_strip(bgr, pred(cv::Rect(0, 0, 80, 60)).clone(), gt), std::invalid_argument);
}

TEST(RenderStrip, LargeFramesShrinkToTheWidthKeepingRegionColours) {
  const cv::Mat bgr(960, 1280, CV_8UC3, cv::Scalar(40, 40, 40));
  cv::Mat gt = cv::Mat::zeros(960, 1280, CV_8UC1);
  gt(cv::Rect(400, 400, 400, 400)).setTo(1);
  const cv::Mat strip = render_strip(bgr, gt, gt);
  EXPECT_EQ(strip.cols, 960);
  EXPECT_EQ(strip.rows, 240);
  EXPECT_EQ(strip.at<cv::Vec3b>(150, 640 + 150), cv::Vec3b(20, 20, 148)) << "the middle of the grasp region";
  EXPECT_EQ(render_strip(cv::Mat(), gt, gt, 300).cols, 300) << "empty image: grey panels";
}

std::vector<PublishedRow> published_rows() {
  return read_paper_tables(fs::path(AFFCTX_SOURCE_DIR) / "eval" / "data" / "paper_tables.csv");
}

TEST(Tables, ReadsThePublishedCsv) {
  const auto rows = published_rows();
  EXPECT_EQ(rows.size(), 20u);
  EXPECT_EQ(rows[0].table, "fmeasure");
  EXPECT_EQ(rows[0].method, "Rezapour Lakani 2018");
  EXPECT_EQ(rows[0].scores[7], "0.29");
  const auto& last = rows.back();
  EXPECT_EQ(last.table, "ablation");
  EXPECT_EQ(last.attention, "yes");
  EXPECT_EQ(last.scores[5], "0.88");
}

TEST(Tables, RejectsBrokenCsv) {
  const fs::path dir = fresh_dir("bad_csv");
  std::ofstream(dir / "t.csv") << "# header\nfmeasure,X,,,0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.4,src\n"
                                  "fmeasure,Y,,,0.1,0.2,oops,0.4,0.5,0.6,0.7,0.4,src\n";
  try {
    read_paper_tables(dir / "t.csv");
    FAIL() << "a non-number accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("t.csv:3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_paper_tables(dir / "missing.csv"), std::runtime_error);
}

TEST(Tables, RendersPublishedRowsAboveOursWithDataNotes) {
  const fs::path synthetic = fresh_dir("run_synthetic"), umd = fresh_dir("run_umd");
  write_fixture_run(synthetic, info_for("synthetic", true, false), false);
  write_fixture_run(umd, info_for("umd", false, true), true);
  const std::vector<EvaluatedRun> runs{read_evaluated_run(synthetic), read_evaluated_run(umd)};
  EXPECT_FALSE(runs[0].ranked);
  ASSERT_TRUE(runs[1].ranked);
  EXPECT_EQ(runs[1].attention, false);

  const std::string md = render_tables(published_rows(), runs, TableFormat::markdown);
  const size_t t1 = md.find("Affordance Segmentation Performance On UMD Dataset (novel category)");
  const size_t t2 = md.find("Affordance Ranking Performance");
  const size_t t3 = md.find("Ablation Study");
  ASSERT_NE(t1, std::string::npos);
  ASSERT_LT(t1, t2);
  ASSERT_LT(t2, t3);
  ASSERT_NE(t3, std::string::npos);
  const std::string fm = md.substr(t1, t2 - t1), ranked = md.substr(t2, t3 - t2), ablation = md.substr(t3);
  EXPECT_LT(fm.find("| AffContext_KL-att-1 | 0.54 |"), fm.find("AffContext (ours) [1]"));
  EXPECT_LT(fm.find("AffContext (ours) [1]"), fm.find("AffContext (ours) [2]"));
  EXPECT_NE(fm.find("[1] " + synthetic.string() + ": computed on synthetic data, category split, test side"),
            std::string::npos)
      << fm;
  EXPECT_NE(fm.find("[2] " + umd.string() + ": computed on real UMD data, category split, test side"),
            std::string::npos);
  // Data in the UMD format that is not recognisably the real dataset (datasets/provenance.h) is called so.
  const fs::path format_only = fresh_dir("run_umd_format");
  write_fixture_run(format_only, info_for("umd_format", true, false), false);
  const std::string md2 = render_tables(published_rows(), {read_evaluated_run(format_only)}, TableFormat::markdown);
  EXPECT_NE(md2.find("computed on UMD-format data, category split"), std::string::npos) << md2;
  EXPECT_EQ(md2.find("real UMD data"), std::string::npos) << md2;
  EXPECT_NE(fm.find("| grasp | cut | scoop | contain | pound | support | wrap-grasp | Average |"), std::string::npos);
  // Only the ranked run enters the ranked table; it is that table's note [1].
  EXPECT_NE(ranked.find("| HMP | 0.16 |"), std::string::npos);
  EXPECT_NE(ranked.find("| AffContext_KL-att | 0.331 |"), std::string::npos);
  EXPECT_NE(ranked.find("[1] " + umd.string()), std::string::npos);
  EXPECT_EQ(ranked.find(synthetic.string()), std::string::npos);
  // The ablation table has the attention/attribute columns with check marks.
  EXPECT_NE(ablation.find("| Method | Attention | Attribute | grasp |"), std::string::npos);
  EXPECT_NE(ablation.find("| Obj-wise+attention | ✓ |  | 0.60 |"), std::string::npos);
  EXPECT_NE(ablation.find("| AffContext (ours) [1] | ✓ |  |"), std::string::npos);
  EXPECT_NE(ablation.find("| AffContext (ours) [2] |  | ✓ |"), std::string::npos);
  // Our numbers: image 0 perfect, image 1 shifted, as in the report test.
  cv::Mat gt = cv::Mat::zeros(30, 40, CV_8UC1), pred = gt.clone();
  gt(cv::Rect(5, 5, 12, 10)).setTo(1);
  pred(cv::Rect(7, 5, 12, 10)).setTo(1);
  char grasp[16];
  std::snprintf(grasp, sizeof grasp, "%.3f", (1.0 + *weighted_fmeasure(pred, gt)) / 2);
  EXPECT_NE(fm.find(std::string("AffContext (ours) [1] | ") + grasp + " |"), std::string::npos) << fm;

  const std::string tex = render_tables(published_rows(), runs, TableFormat::latex);
  EXPECT_NE(tex.find("\\caption{Ablation Study}"), std::string::npos);
  EXPECT_NE(tex.find("AffContext\\_KL-att-1 & 0.54"), std::string::npos);
  EXPECT_NE(tex.find("Obj-wise+attention & \\checkmark &  & 0.60"), std::string::npos);
  EXPECT_NE(tex.find("$^{1}$"), std::string::npos);
  EXPECT_EQ(std::count(tex.begin(), tex.end(), '&') % 2, 0);
}

TEST(Tables, RunErrorsNameTheFileAndKey) {
  const fs::path missing = fresh_dir("run_missing");
  try {
    read_evaluated_run(missing);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("scores.json"), std::string::npos) << e.what();
  }
  const fs::path bad = fresh_dir("run_bad");
  fs::create_directories(bad / "eval");
  std::ofstream(bad / "eval" / "scores.json") << R"({"method": "X", "data": {"kind": "umd", "split": "category",
      "side": "test"}, "fmeasure": {"grasp": 0.5}})";
  try {
    read_evaluated_run(bad);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("\"cut\""), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_table_format("html"), std::invalid_argument);
}

// ---- the commands, through the built executable ----

std::string run_command(const std::string& args, int* status) {
  const testing::Outcome outcome = testing::run_affctx(args);
  *status = outcome.exit_code;
  return outcome.output;
}

TEST(Commands, WfbPrintsTheScoreWithTenDecimals) {
  const fs::path dir = fresh_dir("cmd_wfb");
  cv::Mat gt = cv::Mat::zeros(40, 50, CV_8UC1), pred = gt.clone();
  gt(cv::Rect(12, 10, 18, 10)).setTo(255);
  pred(cv::Rect(14, 12, 18, 10)).setTo(200);
  cv::imwrite((dir / "gt.png").string(), gt);
  cv::imwrite((dir / "pred.png").string(), pred);
  cv::imwrite((dir / "empty.png").string(), cv::Mat::zeros(40, 50, CV_8UC1));
  cv::Mat fg;
  pred.convertTo(fg, CV_64FC1);
  fg /= 255.0;
  char expected[32];
  std::snprintf(expected, sizeof expected, "%.10f\n", *weighted_fmeasure(fg, gt));
  int status = 0;
  EXPECT_EQ(run_command("wfb --pred " + (dir / "pred.png").string() + " --gt " + (dir / "gt.png").string(), &status),
            expected);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(run_command("wfb --pred " + (dir / "gt.png").string() + " --gt " + (dir / "gt.png").string(), &status),
            "1.0000000000\n");
  const std::string empty =
      run_command("wfb --pred " + (dir / "gt.png").string() + " --gt " + (dir / "empty.png").string(), &status);
  EXPECT_NE(empty.find("NaN"), std::string::npos) << empty;
  const std::string missing = run_command("wfb --pred " + (dir / "nope.png").string() + " --gt x.png", &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(missing.find("nope.png"), std::string::npos) << missing;
}

TEST(Commands, TablesFindsThePublishedCsvNextToTheBinary) {
  const fs::path run = fresh_dir("cmd_tables_run");
  write_fixture_run(run, info_for("synthetic", true, true), true);
  int status = 0;
  const std::string md = run_command("tables --runs " + run.string(), &status);
  EXPECT_EQ(status, 0) << md;
  EXPECT_NE(md.find("| DeepLab | 0.55 |"), std::string::npos) << md;
  EXPECT_NE(md.find("computed on synthetic data, category split, test side"), std::string::npos);
  const std::string tex = run_command("tables --format latex --runs " + run.string(), &status);
  EXPECT_EQ(status, 0);
  EXPECT_NE(tex.find("\\begin{tabular}"), std::string::npos);
  run_command("tables --runs " + (run / "nothing").string(), &status);
  EXPECT_NE(status, 0);
}

}  // namespace
}  // namespace affctx::eval
