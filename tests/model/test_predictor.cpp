// The Predictor: one RGB-D frame of any size in, the objects, the label map and the probability maps out, exactly
// as the network gives them for the preprocessed frame; bad frames are errors that say what is wrong.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "datasets/preprocess.h"
#include "datasets/umd_dataset.h"
#include "tests/train/temp_dir.h"
#include "tests/train/tiny_run.h"
#include "model/predictor.h"
#include "train/trainer.h"

namespace affctx::train {
namespace {

// A two-iteration run of the tiny network (its weights barely trained; the tests only need a real run folder).
const std::filesystem::path& tiny_run_dir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path out =
        std::filesystem::temp_directory_path() / ("affctx_predictor_run_" + std::to_string(::getpid()));
    std::filesystem::remove_all(out);
    return train_tiny_run(out, 2, {"model.score_threshold=0", "model.max_detections=3"});
  }();
  return dir;
}

datasets::RawFrame first_test_frame(const Experiment& ex) {
  datasets::DatasetOptions options = ex.data;
  options.cache_dir.clear();
  const datasets::UmdDataset data(options);
  const datasets::FrameRecord& record = data.frame(0);
  return datasets::read_raw_frame(datasets::frame_paths(data.root(), record.tool, record.frame), kTinyWidth,
                                  kTinyHeight);
}

TEST(Predictor, EqualsTheNetworkOnThePreprocessedFrame) {
  const Predictor predictor = Predictor::from_run(tiny_run_dir(), {0.f, {}});
  const datasets::RawFrame raw = first_test_frame(predictor.experiment());
  const Prediction prediction = predictor.predict(raw.bgr, raw.depth);

  const datasets::PreprocessOptions& pre = predictor.experiment().data.preprocess;
  const cv::Mat input = datasets::make_rgbd_input(raw.bgr, raw.depth, pre);
  const datasets::NetworkInput network = datasets::network_input(input, pre);
  const AffordanceMaps maps = predictor.model().infer(
      network.image.reshape({1, 3, network.size.height, network.size.width}), network.scale, raw.bgr.rows, raw.bgr.cols);

  ASSERT_EQ(prediction.label.size(), raw.bgr.size());
  EXPECT_EQ(cv::countNonZero(prediction.label != maps.label), 0);
  ASSERT_EQ(prediction.probability.size(), 7u);
  for (int a = 0; a < 7; ++a) EXPECT_EQ(cv::countNonZero(prediction.probability[a] != maps.probability[a]), 0);
  ASSERT_EQ(prediction.objects.size(), maps.detections.size());
  ASSERT_FALSE(prediction.objects.empty()) << "score threshold 0: the untrained net keeps its top boxes";
  for (size_t i = 1; i < prediction.objects.size(); ++i)
    EXPECT_GE(prediction.objects[i - 1].objectness, prediction.objects[i].objectness) << "highest first";
  EXPECT_TRUE(prediction.zoom_window.empty()) << "zoom 0: no second pass";
}

TEST(Predictor, CountsEachAffordanceInsideTheBox) {
  cv::Mat label(20, 30, CV_8U, cv::Scalar(0));
  label(cv::Rect(2, 2, 5, 4)).setTo(1);    // 20 grasp pixels inside the box
  label(cv::Rect(10, 10, 3, 3)).setTo(4);  // 9 contain pixels inside
  label(cv::Rect(25, 15, 2, 2)).setTo(4);  // 4 outside the box
  std::vector<cv::Mat> probability(7, cv::Mat(20, 30, CV_32F, cv::Scalar(0.25f)));
  probability[0] = cv::Mat(20, 30, CV_32F, cv::Scalar(0.75f));
  PredictedObject object;
  object.box = {0, 0, 19, 14};
  count_affordances(label, probability, object);
  EXPECT_EQ(object.pixels[0], 20);
  EXPECT_EQ(object.pixels[3], 9);
  EXPECT_EQ(object.pixels[1], 0);
  EXPECT_EQ(object.affordance_pixels(), 29);
  EXPECT_FLOAT_EQ(object.mean_probability[0], 0.75f);
  EXPECT_FLOAT_EQ(object.mean_probability[3], 0.25f);
  EXPECT_EQ(object.mean_probability[1], 0.f);
}

TEST(Predictor, TakesFramesOfAnotherSizeAndZoomsOnTheTopObject) {
  const Predictor predictor = Predictor::from_run(tiny_run_dir(), {2.f, {}});
  const datasets::RawFrame raw = first_test_frame(predictor.experiment());
  cv::Mat bgr, depth;
  cv::resize(raw.bgr, bgr, cv::Size(240, 180));
  cv::resize(raw.depth, depth, cv::Size(240, 180), 0, 0, cv::INTER_NEAREST);
  const Prediction prediction = predictor.predict(bgr, depth);
  EXPECT_EQ(prediction.label.size(), cv::Size(240, 180));
  for (const cv::Mat& map : prediction.probability) EXPECT_EQ(map.size(), cv::Size(240, 180));
  EXPECT_FALSE(prediction.zoom_window.empty()) << "zoom 2 with a detection: a second pass";
  EXPECT_LT(prediction.zoom_window.width, 240);
  for (const PredictedObject& object : prediction.objects) {
    EXPECT_GE(object.box[0], -1.f);
    EXPECT_LE(object.box[2], 241.f);
  }
}

TEST(Predictor, RefusesFramesItCannotRead) {
  const Predictor predictor = Predictor::from_run(tiny_run_dir());
  const cv::Mat bgr(120, 160, CV_8UC3, cv::Scalar(1, 2, 3));
  const cv::Mat depth(120, 160, CV_16U, cv::Scalar(800));
  const auto message = [&](const cv::Mat& b, const cv::Mat& d) {
    try {
      predictor.predict(b, d, "cam.jpg");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(bgr, cv::Mat(60, 80, CV_16U, cv::Scalar(800))).find("depth image is 80x60 but the colour image 160x120"),
            std::string::npos);
  EXPECT_NE(message(bgr, cv::Mat()).find("depth image is empty"), std::string::npos);
  EXPECT_NE(message(cv::Mat(), depth).find("colour image is empty"), std::string::npos);
  EXPECT_NE(message(cv::Mat(120, 160, CV_8UC1), depth).find("3 channels"), std::string::npos);
  EXPECT_NE(message(bgr, cv::Mat(120, 160, CV_8UC3)).find("16-bit"), std::string::npos);
  EXPECT_NE(message(bgr, depth).find("no error"), std::string::npos);
  EXPECT_THROW(Predictor::from_run("/nonexistent/run"), std::runtime_error);
}

}  // namespace
}  // namespace affctx::train
