// The network learns: on two hand-drawn RGB-D images at the CPU-scale config, training drives the total loss down
// by at least 90%, and inference then finds the object (box IoU >= 0.7) and labels its pixels (accuracy >= 0.9).
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "layers/affcontext.h"
#include "model/experiment.h"
#include "train/sgd.h"

namespace affctx {
namespace {

struct Scene {
  Tensor image;  // [1, 3, H, W]
  GroundTruth gt;
};

// A tool lying on a table: a grasp handle and a cut blade (first scene) or a pound head (second), raised above
// the table in the depth channel and coloured differently from it.
Scene make_scene(int variant, int height, int width) {
  cv::Mat label = cv::Mat::zeros(height, width, CV_8UC1);
  const int y0 = height / 2 - 8 + 6 * variant, x0 = width / 5;
  cv::rectangle(label, cv::Rect(x0, y0, width / 3, 14), cv::Scalar(1), cv::FILLED);
  if (variant == 0) {
    cv::rectangle(label, cv::Rect(x0 + width / 3, y0 - 4, width / 4, 22), cv::Scalar(2), cv::FILLED);
  } else {
    cv::rectangle(label, cv::Rect(x0 + width / 3, y0 - 16, width / 6, 46), cv::Scalar(5), cv::FILLED);
  }
  Scene s;
  s.image = Tensor({1, 3, height, width});
  const int64_t plane = static_cast<int64_t>(height) * width;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const int l = label.at<uint8_t>(y, x);
      const int64_t p = static_cast<int64_t>(y) * width + x;
      const float texture = static_cast<float>(((x / 6 + y / 6) % 2) * 10);
      s.image[p] = l == 0 ? -60.0f + 0.3f * y : 40.0f + 25.0f * (l == 1);       // depth - 144
      s.image[plane + p] = l == 0 ? texture - 20 : (l == 1 ? -60.0f : 70.0f);   // green - mean
      s.image[2 * plane + p] = l == 0 ? texture : (l == 2 ? -50.0f : 60.0f);    // red - mean
    }
  cv::Rect box = cv::boundingRect(label);
  s.gt.box = {static_cast<float>(box.x), static_cast<float>(box.y), static_cast<float>(box.x + box.width - 1),
              static_cast<float>(box.y + box.height - 1)};
  s.gt.label = label;
  for (int a = 0; a < kNumAffordances; ++a) {
    cv::Mat rank = cv::Mat::zeros(height, width, CV_8UC1);
    rank.setTo(1, label == a + 1);
    s.gt.ranks.push_back(rank);
    s.gt.attributes[a] = cv::countNonZero(label == a + 1) > 0 ? 1.0f : 0.0f;
  }
  return s;
}

TEST(Overfit, TwoImagesLossFallsAndInferenceRecoversThem) {
  Config config = Config::load(AFFCTX_SOURCE_DIR "/configs/affcontext_cpu.yaml",
                                             {"model.dropout=0", "model.score_threshold=0.5"});
  const train::Experiment ex = train::read_experiment(config, AFFCTX_SOURCE_DIR "/configs/affcontext_cpu.yaml");
  Rng init_rng(7);
  AffContext model(ex.model, init_rng);
  const std::vector<NamedParameter> params = model.named_parameters();
  train::SgdOptions opt;
  opt.momentum = 0.9f;
  opt.weight_decay = 0.0f;
  opt.clip_grad_norm = 20.0f;
  train::Sgd sgd(params, opt, train::parameter_rules(ex.solver, params));
  const std::vector<Scene> scenes{make_scene(0, 96, 128), make_scene(1, 96, 128)};
  Rng rng(11);
  const int iterations = 300;
  double first = 0, last = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int it = 0; it < iterations; ++it) {
    const Scene& s = scenes[it % 2];
    const LossTerms losses = model.forward_train(s.image, 1.0f, s.gt, rng);
    const double total = losses.total.item();
    ASSERT_TRUE(std::isfinite(total)) << "iteration " << it;
    if (it < 10) first += total / 10;
    if (it >= iterations - 10) last += total / 10;
    losses.total.backward();
    const double warm = std::min(1.0, (it + 1) / 50.0);
    sgd.step(static_cast<float>(0.01 * warm));
    sgd.zero_grad();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "overfit: mean total loss " << first << " -> " << last << " in " << iterations << " iterations, "
            << seconds << " s\n";
  EXPECT_LT(last, 0.1 * first);

  model.train(false);
  for (const Scene& s : scenes) {
    const AffordanceMaps maps = model.infer(s.image, 1.0f, 96, 128);
    ASSERT_FALSE(maps.detections.empty());
    EXPECT_GE(box_iou(maps.detections[0].box, s.gt.box), 0.7f);
    int correct = 0, object = 0;
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 128; ++x) {
        const int l = s.gt.label.at<uint8_t>(y, x);
        if (l == 0) continue;
        ++object;
        correct += maps.label.at<uint8_t>(y, x) == l;
      }
    EXPECT_GE(static_cast<double>(correct) / object, 0.9);
  }
}

}  // namespace
}  // namespace affctx
