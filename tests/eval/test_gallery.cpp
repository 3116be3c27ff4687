// The gallery of an evaluated run (eval/gallery.h): the pick rule on hand-made scores, the written folder and json,
// and `evaluate` of a tiny trained run against its own per_image.csv.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "eval/evaluate.h"
#include "eval/gallery.h"
#include "eval/report.h"
#include "tests/train/temp_dir.h"
#include "tests/train/tiny_run.h"

namespace affctx::eval {
namespace {

namespace fs = std::filesystem;

constexpr int kGrasp = 0, kCut = 1, kScoop = 2;  // AffordanceScores indices

ImageScores frame(const std::string& id, std::map<int, double> fmeasure) {
  ImageScores s;
  s.id = id;
  for (const auto& [a, v] : fmeasure) s.fmeasure[a] = v;
  return s;
}

std::string describe(const GalleryPick& p) {
  return std::string(affordance_keys()[p.affordance]) + " " + p.pick + " " + std::to_string(p.frame);
}

TEST(PickGallery, BestMedianWorstPerAffordanceWithTiesInFrameOrder) {
  // grasp: 0.5 0.2 0.9 0.2 0.7 -> ascending frames 1 3 0 4 2 (the tied 0.2s in frame order); median at (5-1)/2.
  // cut: frames 0 and 2 tie at 0.8 -> ascending 0 2; median at (2-1)/2 = 0. scoop: frame 3 only. Others absent.
  const std::vector<ImageScores> scores = {
      frame("f0", {{kGrasp, 0.5}, {kCut, 0.8}}), frame("f1", {{kGrasp, 0.2}}),
      frame("f2", {{kGrasp, 0.9}, {kCut, 0.8}}), frame("f3", {{kGrasp, 0.2}, {kScoop, 0.3}}),
      frame("f4", {{kGrasp, 0.7}})};
  const std::vector<GalleryPick> picks = pick_gallery(scores);
  std::vector<std::string> got;
  for (const GalleryPick& p : picks) got.push_back(describe(p));
  const std::vector<std::string> expected = {"grasp best 2", "grasp median 0", "grasp worst 1",
                                             "cut best 2",   "cut median 0",   "cut worst 0",
                                             "scoop best 3", "scoop median 3", "scoop worst 3"};
  EXPECT_EQ(got, expected);
  EXPECT_DOUBLE_EQ(picks[0].fmeasure, 0.9);
  EXPECT_DOUBLE_EQ(picks[1].fmeasure, 0.5);
  EXPECT_DOUBLE_EQ(picks[2].fmeasure, 0.2);
  EXPECT_DOUBLE_EQ(picks[6].fmeasure, 0.3);
  EXPECT_EQ(gallery_frames(picks), (std::vector<size_t>{0, 1, 2, 3}));
}

TEST(PickGallery, EvenCountTakesTheLowerMedianAndNoScoresPickNothing) {
  const std::vector<ImageScores> scores = {frame("a", {{kCut, 0.1}}), frame("b", {{kCut, 0.4}}),
                                           frame("c", {{kCut, 0.3}}), frame("d", {{kCut, 0.2}})};
  const std::vector<GalleryPick> picks = pick_gallery(scores);
  ASSERT_EQ(picks.size(), 3u);
  EXPECT_EQ(describe(picks[1]), "cut median 3");  // ascending a d c b: index (4-1)/2 = 1 is d
  EXPECT_TRUE(pick_gallery({frame("empty", {}), frame("empty2", {})}).empty());
  EXPECT_TRUE(pick_gallery({}).empty());
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(WriteGallery, OneFilePerFrameAndNoStaleFiles) {
  train::TempDir dir;
  const fs::path eval_dir = dir / "eval";
  train::write_text(eval_dir / "gallery" / "stale_frame.jpg", "old");
  const std::vector<ImageScores> scores = {frame("knife_01_00000001", {{kGrasp, 0.5}, {kCut, 0.25}}),
                                           frame("cup/02", {{kGrasp, 0.75}})};
  const std::vector<GalleryPick> picks = pick_gallery(scores);
  const cv::Mat label = cv::Mat::zeros(30, 40, CV_8UC1);
  const std::map<size_t, cv::Mat> strips = {{0, render_strip(cv::Mat(), label, label)},
                                            {1, render_strip(cv::Mat(), label, label)}};
  const nlohmann::json gallery = write_gallery(eval_dir, picks, scores, strips);
  EXPECT_EQ(gallery, nlohmann::json::parse(read_text(eval_dir / "gallery.json")));
  EXPECT_EQ(gallery["format"], "affctx-gallery-1");
  ASSERT_EQ(gallery["entries"].size(), 6u);
  EXPECT_EQ(gallery["entries"][0],
            nlohmann::json({{"affordance", "grasp"}, {"pick", "best"}, {"image", "cup/02"}, {"fmeasure", 0.75},
                            {"file", "gallery/cup_02.jpg"}}));
  EXPECT_EQ(gallery["entries"][3]["affordance"], "cut");
  std::set<std::string> files;
  for (const auto& entry : fs::directory_iterator(eval_dir / "gallery")) files.insert(entry.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"cup_02.jpg", "knife_01_00000001.jpg"}));
  EXPECT_EQ(cv::imread((eval_dir / "gallery" / "cup_02.jpg").string()).cols, 120);
  for (const auto& entry : fs::directory_iterator(eval_dir))
    EXPECT_EQ(entry.path().filename().string().rfind(".", 0), std::string::npos) << entry.path() << " left behind";

  EXPECT_THROW(write_gallery(eval_dir, picks, scores, {{0, strips.at(0)}}), std::invalid_argument);
  EXPECT_TRUE(fs::exists(eval_dir / "gallery.json")) << "a refused gallery leaves the old one";
  EXPECT_TRUE(remove_gallery(eval_dir));
  EXPECT_FALSE(fs::exists(eval_dir / "gallery.json"));
  EXPECT_FALSE(fs::exists(eval_dir / "gallery"));
  EXPECT_FALSE(remove_gallery(eval_dir));
}

// per_image.csv's fmeasure columns: image id -> affordance index -> score (absent: empty cell).
std::map<std::string, std::map<int, double>> read_fmeasures(const fs::path& csv) {
  std::map<std::string, std::map<int, double>> out;
  std::istringstream lines(read_text(csv));
  std::string line;
  std::getline(lines, line);  // header
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    for (int a = 0; a < kNumAffordances; ++a)
      if (a + 1 < static_cast<int>(cells.size()) && !cells[a + 1].empty()) out[cells[0]][a] = std::stod(cells[a + 1]);
  }
  return out;
}

TEST(Evaluate, WritesTheGalleryOfItsPerImageScores) {
  train::TempDir dir;
  const fs::path run = train::train_tiny_run(dir / "run", 3, {"model.score_threshold=0"});
  const train::Predictor predictor = train::Predictor::from_run(run, {});
  EvaluationOptions options;
  options.out_dir = dir / "out";
  options.overlays = 0;
  std::ostringstream log;
  options.log = &log;
  evaluate(predictor, options);
  const fs::path eval_dir = dir / "out" / "eval";

  const auto csv = read_fmeasures(eval_dir / "per_image.csv");
  const nlohmann::json gallery = nlohmann::json::parse(read_text(eval_dir / "gallery.json"));
  std::map<std::string, std::map<std::string, nlohmann::json>> entries;  // affordance -> pick -> entry
  std::set<std::string> images;
  for (const nlohmann::json& e : gallery.at("entries")) {
    entries[e.at("affordance").get<std::string>()][e.at("pick").get<std::string>()] = e;
    images.insert(e.at("image").get<std::string>());
  }
  EXPECT_NE(log.str().find("gallery: " + (eval_dir / "gallery.json").string() + " (" +
                           std::to_string(images.size()) + " frames)"),
            std::string::npos)
      << log.str();
  int affordances_scored = 0;
  for (int a = 0; a < kNumAffordances; ++a) {
    const std::string key(affordance_keys()[a]);
    std::vector<double> column;
    for (const auto& [id, row] : csv)
      if (row.count(a)) column.push_back(row.at(a));
    if (column.empty()) {
      EXPECT_FALSE(entries.count(key)) << key << " is absent from every frame";
      continue;
    }
    ++affordances_scored;
    ASSERT_EQ(entries[key].size(), 3u) << key;
    std::sort(column.begin(), column.end());
    const std::map<std::string, double> expected = {
        {"best", column.back()}, {"median", column[(column.size() - 1) / 2]}, {"worst", column.front()}};
    for (const auto& [pick, score] : expected) {
      const nlohmann::json& e = entries[key][pick];
      EXPECT_NEAR(e.at("fmeasure").get<double>(), score, 1e-12) << key << " " << pick;
      EXPECT_NEAR(csv.at(e.at("image").get<std::string>()).at(a), score, 1e-12) << key << " " << pick << ": the csv's cell of its image";
      const cv::Mat picture = cv::imread((eval_dir / e.at("file").get<std::string>()).string());
      ASSERT_FALSE(picture.empty()) << e.at("file");
      EXPECT_EQ(picture.cols, 3 * train::kTinyWidth);
      EXPECT_EQ(picture.rows, train::kTinyHeight);
    }
  }
  EXPECT_GT(affordances_scored, 0);
  EXPECT_EQ(static_cast<size_t>(std::distance(fs::directory_iterator(eval_dir / "gallery"), {})), images.size())
      << "one file per chosen frame";

  options.gallery = false;
  log.str("");
  evaluate(predictor, options);
  EXPECT_FALSE(fs::exists(eval_dir / "gallery.json")) << "no gallery: an earlier one is removed";
  EXPECT_FALSE(fs::exists(eval_dir / "gallery"));
  EXPECT_NE(log.str().find("gallery: off"), std::string::npos) << log.str();
}

}  // namespace
}  // namespace affctx::eval
