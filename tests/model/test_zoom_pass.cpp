// eval.zoom: the second pass replaces the maps inside the window zoomed onto the top detection, and nothing else.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "datasets/frame_io.h"
#include "model/zoom_pass.h"
#include "tests/small_affcontext.h"

namespace affctx::train {
namespace {

TEST(ZoomPass, ReplacesTheMapsInsideTheWindowOnly) {
  Rng init(3);
  const AffContext model(affctx::testing::small_affcontext_config(), init);
  datasets::RawFrame raw;
  raw.bgr = cv::Mat(96, 128, CV_8UC3);
  cv::randu(raw.bgr, 0, 255);
  raw.depth = cv::Mat(96, 128, CV_16U, cv::Scalar(800));
  datasets::PreprocessOptions preprocess;
  preprocess.shorter_side = 48;
  preprocess.max_side = 64;

  const cv::Mat input = datasets::make_rgbd_input(raw.bgr, raw.depth, preprocess);

  AffordanceMaps first;
  first.label = cv::Mat(96, 128, CV_8U, cv::Scalar(7));
  for (int a = 0; a < 7; ++a) first.probability.push_back(cv::Mat(96, 128, CV_32F, cv::Scalar(0.5f)));
  Detection weak, strong;
  weak.box = {0, 0, 20, 20};
  weak.score = 0.2f;
  strong.box = {80, 50, 100, 66};
  strong.score = 0.9f;
  first.detections = {weak, strong};

  cv::Rect window;
  const AffordanceMaps refined = zoom_pass(model, input, preprocess, first, 2.f, &window);
  EXPECT_EQ(window, datasets::zoom_window(strong.box, 128, 96, 2.f)) << "the window is on the top detection";
  EXPECT_EQ(window.size(), cv::Size(64, 48));
  cv::Mat outside(96, 128, CV_8U, cv::Scalar(1));
  outside(window).setTo(0);
  EXPECT_EQ(cv::countNonZero((refined.label != 7) & outside), 0) << "outside the window: the first pass";
  EXPECT_EQ(cv::countNonZero(refined.probability[2] != 0.5f & outside), 0);
  EXPECT_GT(cv::countNonZero(refined.probability[2](window) != 0.5f), 0) << "inside: the second pass's maps";
  EXPECT_GE(refined.detections.size(), 2u);

  const AffordanceMaps same = zoom_pass(model, input, preprocess, first, 1.f);
  EXPECT_EQ(cv::countNonZero(same.label != first.label), 0) << "zoom 1: no second pass";
  AffordanceMaps none = first;
  none.detections.clear();
  EXPECT_EQ(cv::countNonZero(zoom_pass(model, input, preprocess, none, 2.f).label != 7), 0) << "no detection: none";
}

}  // namespace
}  // namespace affctx::train
