// Detection accuracy of class models on hand-made detections: recall at IoU 0.5, the best-scoring overlapping
// detection's class, the top-scoring detection's class per frame, per category and overall, and its CSV.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "datasets/umd_format.h"
#include "eval/detection_accuracy.h"
#include "layers/affcontext_config.h"
#include "tests/train/temp_dir.h"

namespace affctx::eval {
namespace {

train::PredictedObject detection(Box box, float score, const std::string& category) {
  train::PredictedObject d;
  d.box = box;
  d.objectness = score;
  d.category = datasets::category_index(category);
  return d;
}

const Box kGt{10, 10, 49, 49};          // 40 x 40
const Box kOnTarget{12, 10, 51, 49};    // IoU 38*40 / (42*40) = 0.90
const Box kOffTarget{30, 10, 69, 49};   // IoU 20*40 / (60*40) = 0.33

TEST(DetectionAccuracy, CountsRecallClassAccuracyAndTopFramePerCategory) {
  DetectionAccuracy accuracy;
  const int mug = datasets::category_index("mug"), knife = datasets::category_index("knife");
  // mug frame 1: the best overlapping detection is a mug, though a higher-scoring knife lies off target: correct
  // and detected, but the frame's top detection is wrong.
  accuracy.add_frame(kGt, mug, {detection(kOnTarget, 0.6f, "mug"), detection(kOnTarget, 0.5f, "cup"),
                                detection(kOffTarget, 0.9f, "knife")});
  // mug frame 2: only an off-target mug: not detected, not correct, but its top detection has the right class.
  accuracy.add_frame(kGt, mug, {detection(kOffTarget, 0.7f, "mug")});
  // knife frame: the best-scoring overlapping detection is a spoon: detected, wrong class, wrong top.
  accuracy.add_frame(kGt, knife, {detection(kOnTarget, 0.4f, "knife"), detection(kOnTarget, 0.8f, "spoon")});
  // knife frame without detections.
  accuracy.add_frame(kGt, knife, {});

  const DetectionCounts& m = accuracy.category(mug);
  EXPECT_EQ(m.objects, 2);
  EXPECT_EQ(m.detected, 1);
  EXPECT_EQ(m.correct, 1);
  EXPECT_EQ(m.frames_top_correct, 1);
  EXPECT_DOUBLE_EQ(m.recall(), 0.5);
  EXPECT_DOUBLE_EQ(m.accuracy(), 0.5);
  EXPECT_DOUBLE_EQ(m.frame_accuracy(), 0.5);
  const DetectionCounts& k = accuracy.category(knife);
  EXPECT_EQ(k.objects, 2);
  EXPECT_EQ(k.detected, 1);
  EXPECT_EQ(k.correct, 0);
  EXPECT_EQ(k.frames_top_correct, 0);
  const DetectionCounts all = accuracy.overall();
  EXPECT_EQ(all.objects, 4);
  EXPECT_DOUBLE_EQ(all.recall(), 0.5);
  EXPECT_DOUBLE_EQ(all.accuracy(), 0.25);
  EXPECT_DOUBLE_EQ(all.frame_accuracy(), 0.25);
  EXPECT_TRUE(std::isnan(accuracy.category(datasets::category_index("bowl")).accuracy()));

  const nlohmann::json j = accuracy.to_json();
  EXPECT_DOUBLE_EQ(j["overall"]["accuracy"].get<double>(), 0.25);
  EXPECT_EQ(j["per_category"]["mug"]["objects"].get<int>(), 2);
  EXPECT_FALSE(j["per_category"].contains("bowl")) << "categories without objects are left out";

  train::TempDir dir;
  accuracy.write_csv(dir.path());
  std::ifstream in(dir / "detection_accuracy.csv");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(),
            "category,objects,detected,recall,correct,accuracy,frames,frames_top_correct,frame_accuracy\n"
            "knife,2,1,0.500000,0,0.000000,2,0,0.000000\n"
            "mug,2,1,0.500000,1,0.500000,2,1,0.500000\n"
            "overall,4,2,0.500000,1,0.250000,4,1,0.250000\n");
  EXPECT_NE(accuracy.table().find("overall"), std::string::npos);
}

TEST(DetectionAccuracy, TheNetworksCategoriesAreTheDatasets) {
  // layers/ cannot see datasets/: its class count must be the datasets' (the same order is documented there).
  EXPECT_EQ(static_cast<size_t>(kNumObjectCategories), datasets::umd_categories().size());
}

TEST(DetectionAccuracy, TheThresholdIsInclusiveAndACategoryOutOfRangeIsAnError) {
  DetectionAccuracy accuracy(0.9f);
  const Box exact{0, 0, 9, 9}, ninety{1, 0, 9, 9};  // IoU 90 / 100 = 0.9
  accuracy.add_frame(exact, 3, {detection(ninety, 0.5f, datasets::umd_categories()[3].name)});
  EXPECT_EQ(accuracy.overall().correct, 1);
  EXPECT_THROW(accuracy.add_frame(exact, 17, {}), std::invalid_argument);
  EXPECT_THROW(accuracy.add_frame(exact, -1, {}), std::invalid_argument);
}

}  // namespace
}  // namespace affctx::eval
