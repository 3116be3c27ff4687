// The class-aware detector (model.detector: classes) end to end on the tiny synthetic set: a few training
// iterations, the Predictor's category-labelled objects, `affctx eval`'s detection accuracy beside the weighted
// F-measure, and `affctx infer`'s detections.json with "class", "box" and "score".
#include <gtest/gtest.h>

#include <fstream>

#include "datasets/frame_io.h"
#include "datasets/umd_format.h"
#include "eval/evaluate.h"
#include "eval/prediction_io.h"
#include "tests/run_affctx.h"
#include "tests/train/temp_dir.h"
#include "tests/train/tiny_run.h"
#include "train/trainer.h"

namespace affctx::eval {
namespace {

// The tiny set's tools are one per category, so the instance split has no test side: an image-wise split puts
// every category on both sides.
std::filesystem::path train_tiny_class_run(const std::filesystem::path& run) {
  return train::train_tiny_run(run, 4,
                               {"model.detector=classes", "model.score_threshold=0", "model.max_detections=3",
                                "data.split=image", "data.image_test_fraction=0.5"});
}

TEST(ClassDetectorRun, TrainsPredictsCategoriesAndReportsDetectionAccuracy) {
  train::TempDir dir;
  const std::filesystem::path run = train_tiny_class_run(dir / "run");
  const train::Predictor predictor = train::Predictor::from_run(run, {0.f, {}});
  EXPECT_EQ(predictor.experiment().model.detector, "classes");
  EXPECT_EQ(predictor.experiment().model.variant_name(), "AffContext+classes");

  const std::filesystem::path tool = train::tiny_dataset() / "tools" / "knife_01";
  const std::string rgb = (tool / "knife_01_00000001_rgb.jpg").string();
  const datasets::RgbdImage image = datasets::read_rgbd(rgb, (tool / "knife_01_00000001_depth.png").string());
  const train::Prediction prediction = predictor.predict(image.bgr, image.depth, rgb);
  ASSERT_FALSE(prediction.objects.empty()) << "score threshold 0: the barely trained net keeps its top boxes";
  for (const train::PredictedObject& object : prediction.objects) {
    EXPECT_GE(object.category, 0);
    EXPECT_LT(object.category, static_cast<int>(datasets::umd_categories().size()));
  }

  // detections.json: "class" (the category's name), "box", "score", read back with the category.
  const nlohmann::json j = prediction_to_json(prediction, {rgb, "", "w.h5"});
  for (size_t i = 0; i < prediction.objects.size(); ++i) {
    const nlohmann::json& d = j["detections"][i];
    EXPECT_EQ(d.at("class").get<std::string>(), datasets::umd_categories()[prediction.objects[i].category].name);
    EXPECT_EQ(d.at("box").size(), 4u);
    EXPECT_FLOAT_EQ(d.at("score").get<float>(), prediction.objects[i].objectness);
  }
  const std::vector<train::PredictedObject> back = objects_from_json(j, "detections.json");
  ASSERT_EQ(back.size(), prediction.objects.size());
  EXPECT_EQ(back[0].category, prediction.objects[0].category);
  nlohmann::json unknown = j;
  unknown["detections"][0]["class"] = "teapot";
  EXPECT_THROW(objects_from_json(unknown, "x.json"), std::runtime_error);

  EvaluationOptions options;
  options.out_dir = dir / "out";
  options.limit = 4;
  options.overlays = 0;
  std::ostringstream log;
  options.log = &log;
  const nlohmann::json scores = evaluate(predictor, options);
  ASSERT_TRUE(scores.contains("detection_accuracy")) << scores.dump();
  EXPECT_EQ(scores["detection_accuracy"]["overall"]["objects"].get<int>(), 4);
  EXPECT_EQ(scores["method"].get<std::string>(), "AffContext+classes");
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "eval" / "detection_accuracy.csv"));
  EXPECT_NE(log.str().find("detection accuracy"), std::string::npos) << log.str();

  const testing::Outcome infer = testing::run_affctx("infer --run " + run.string() + " --rgb " + rgb + " --out " +
                                                     (dir / "infer").string() + " --zoom 0");
  ASSERT_EQ(infer.exit_code, 0) << infer.output;
  EXPECT_NE(infer.output.find(" score "), std::string::npos) << infer.output;
  std::ifstream in(dir / "infer" / "detections.json");
  const nlohmann::json written = nlohmann::json::parse(in);
  ASSERT_FALSE(written["detections"].empty());
  EXPECT_TRUE(written["detections"][0].contains("class"));
  const std::string name = written["detections"][0]["class"].get<std::string>();
  EXPECT_NE(infer.output.find("#1 " + name + " box ["), std::string::npos) << infer.output;
}

}  // namespace
}  // namespace affctx::eval
