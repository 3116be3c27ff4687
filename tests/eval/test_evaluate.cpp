// eval::evaluate (what `affctx eval` runs) scores every frame of the side through the Predictor, and gives the same
// per-image scores as the network run directly on the loader's cached samples (the path it replaced).
#include <gtest/gtest.h>

#include <fstream>

#include "datasets/umd_dataset.h"
#include "eval/evaluate.h"
#include "eval/prediction_io.h"
#include "eval/protocol.h"
#include "tests/train/temp_dir.h"
#include "tests/train/tiny_run.h"
#include "train/trainer.h"

namespace affctx::eval {
namespace {

TEST(Evaluate, ScoresTheSideAsTheNetworkOnTheLoadersSamples) {
  train::TempDir dir;
  const std::filesystem::path run = train::train_tiny_run(dir / "run", 3, {"model.score_threshold=0"});

  const train::Predictor predictor = train::Predictor::from_run(run, {0.f, {}});  // the loader path has no zoom
  EvaluationOptions options;
  options.out_dir = dir / "out";
  options.limit = 4;
  options.overlays = 1;
  const nlohmann::json scores = evaluate(predictor, options);
  EXPECT_EQ(scores.at("images").get<int>(), 4);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "eval" / "scores.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "eval" / "per_image.csv"));

  // The same frames the old way: the loader's preprocessed sample, the network, the full-resolution labels.
  datasets::DatasetOptions data_options = predictor.experiment().data;
  data_options.flip = false;
  data_options.object_zoom = 0;
  data_options.side = datasets::Side::kTest;
  const datasets::UmdDataset data(data_options);
  ProtocolAccumulator accumulator;
  for (size_t i = 0; i < 4; ++i) {
    const datasets::UmdSample sample = data.get(i);
    const datasets::FullResolutionLabels full = data.full_resolution_labels(i);
    EvalImage image;
    image.id = sample.id;
    image.gt_label = full.label;
    image.pred_label = predictor.model()
                           .infer(sample.image.reshape({1, 3, sample.image.size(1), sample.image.size(2)}),
                                  sample.scale, full.label.rows, full.label.cols)
                           .label;
    accumulator.add_image(std::move(image));
  }
  const ProtocolTable expected = summarise_fmeasure(accumulator.finish(), false);
  for (size_t a = 0; a < affordance_keys().size(); ++a) {
    const auto& got = scores["fmeasure"][std::string(affordance_keys()[a])];
    ASSERT_EQ(got.is_null(), !expected.per_affordance[a].has_value()) << affordance_keys()[a];
    if (!got.is_null()) EXPECT_NEAR(got.get<double>(), *expected.per_affordance[a], 1e-12) << affordance_keys()[a];
  }

  options.side = "train";
  options.limit = 0;
  options.out_dir = dir / "train_side";
  EXPECT_GT(evaluate(predictor, options).at("images").get<int>(), 4) << "limit 0: every frame of the side";
}

TEST(PredictionIo, WritesAndReadsBackTheDetections) {
  train::TempDir dir;
  train::Prediction prediction;
  prediction.label = cv::Mat(30, 40, CV_8U, cv::Scalar(0));
  prediction.label(cv::Rect(5, 5, 10, 10)).setTo(2);
  prediction.probability.assign(7, cv::Mat(30, 40, CV_32F, cv::Scalar(0.5f)));
  train::PredictedObject object;
  object.box = {4, 4, 16, 16};
  object.objectness = 0.9f;
  train::count_affordances(prediction.label, prediction.probability, object);
  prediction.objects = {object};
  const cv::Mat bgr(30, 40, CV_8UC3, cv::Scalar(10, 20, 30));
  write_prediction(dir.path(), prediction, bgr, {"a_rgb.jpg", "a_depth.png", "w.h5"}, true);
  for (const char* f : {"detections.json", "label.png", "overlay.png", "maps/cut.png", "maps/wrap_grasp.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  std::ifstream in(dir / "detections.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const std::vector<train::PredictedObject> back = objects_from_json(j, "detections.json");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].pixels[1], 100);
  EXPECT_FLOAT_EQ(back[0].objectness, 0.9f);
  EXPECT_EQ(describe_object(back[0], 1), "#1 box [4 4 16 16] objectness 0.900: cut 100 px (p 0.50)");
  EXPECT_THROW(objects_from_json(nlohmann::json::object(), "x.json"), std::runtime_error);
}

}  // namespace
}  // namespace affctx::eval
