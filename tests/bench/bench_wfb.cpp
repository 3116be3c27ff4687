// Speed of the metric on synthetic 640x480 maps: one WFb, one image's 7 affordances, and the whole real test
// side's worth (7,969 images x 7 affordances) through the parallel accumulator. scripts/bench_wfb.sh runs it.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "eval/protocol.h"
#include "eval/wfb.h"

namespace affctx::eval {
namespace {

constexpr int kRows = 480, kCols = 640;
constexpr int kTestSideImages = 7969;  // the category split's test side (docs/design/datasets.md)

// A tool-like object: an ellipse cut into 7 bands, one per affordance, so every affordance is present; the
// prediction is the same object moved a few pixels with ragged part boundaries and a few stray blobs.
EvalImage synthetic_scene(int index, bool with_probabilities) {
  std::mt19937 rng(1000 + index);
  std::uniform_int_distribution<int> cx(220, 420), cy(160, 320), ax(110, 180), ay(50, 90), jitter(-5, 5);
  std::uniform_real_distribution<double> angle(0.0, 180.0);
  EvalImage image;
  image.id = "synthetic_" + std::to_string(index);
  const cv::Point centre(cx(rng), cy(rng));
  const cv::Size axes(ax(rng), ay(rng));
  const double theta = angle(rng);
  auto draw = [&](cv::Mat& label, cv::Point offset, int boundary_jitter) {
    cv::Mat object = cv::Mat::zeros(kRows, kCols, CV_8UC1);
    cv::ellipse(object, centre + offset, axes, theta, 0, 360, cv::Scalar(1), cv::FILLED);
    label = cv::Mat::zeros(kRows, kCols, CV_8UC1);
    const double c = std::cos(theta * CV_PI / 180.0), s = std::sin(theta * CV_PI / 180.0);
    for (int y = 0; y < kRows; ++y) {
      const uint8_t* o = object.ptr<uint8_t>(y);
      uint8_t* l = label.ptr<uint8_t>(y);
      for (int x = 0; x < kCols; ++x) {
        if (!o[x]) continue;
        const double along = (x - centre.x) * c + (y - centre.y) * s + axes.width;  // 0 .. 2 * width
        const int band = static_cast<int>((along + boundary_jitter * std::sin(0.3 * y)) * 7 / (2.0 * axes.width));
        l[x] = static_cast<uint8_t>(1 + std::clamp(band, 0, 6));
      }
    }
  };
  draw(image.gt_label, {0, 0}, 0);
  draw(image.pred_label, {jitter(rng), jitter(rng)}, 6);
  std::uniform_int_distribution<int> bx(0, kCols - 1), by(0, kRows - 1), label(1, 7);
  for (int k = 0; k < 3; ++k) cv::circle(image.pred_label, {bx(rng), by(rng)}, 6, cv::Scalar(label(rng)), cv::FILLED);

  if (with_probabilities) {
    // Softened one-hot maps (never exactly 0: the worst case for the metric, which skips zero-error pixels) and
    // ranks: each part ranks its own affordance 1 and the next one 2.
    for (int a = 1; a <= kNumAffordances; ++a) {
      cv::Mat prob;
      cv::Mat(image.pred_label == a).convertTo(prob, CV_32FC1, 0.9 / 255.0, 0.01);
      cv::GaussianBlur(prob, prob, {9, 9}, 3.0);
      image.prob.push_back(prob);
      cv::Mat rank = cv::Mat::zeros(kRows, kCols, CV_8UC1);
      rank.setTo(1, image.gt_label == a);
      rank.setTo(2, image.gt_label == (a % kNumAffordances) + 1);
      image.gt_rank.push_back(rank);
    }
  }
  return image;
}

const std::vector<EvalImage>& scene_pool() {
  static const std::vector<EvalImage> pool = [] {
    std::vector<EvalImage> scenes;
    for (int i = 0; i < 32; ++i) scenes.push_back(synthetic_scene(i, false));
    return scenes;
  }();
  return pool;
}

void BM_WfbBinaryMask(benchmark::State& state) {
  const EvalImage& scene = scene_pool()[0];
  const cv::Mat pred = scene.pred_label == 1, gt = scene.gt_label == 1;
  for (auto _ : state) benchmark::DoNotOptimize(weighted_fmeasure(pred, gt));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_WfbBinaryMask)->Unit(benchmark::kMillisecond);

void BM_WfbContinuousMap(benchmark::State& state) {
  static const EvalImage scene = synthetic_scene(0, true);
  const cv::Mat gt = scene.gt_label == 1;
  for (auto _ : state) benchmark::DoNotOptimize(weighted_fmeasure(scene.prob[0], gt));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_WfbContinuousMap)->Unit(benchmark::kMillisecond);

void BM_ScoreImageAllAffordances(benchmark::State& state) {
  const EvalImage& scene = scene_pool()[1];
  for (auto _ : state) benchmark::DoNotOptimize(score_affordances(scene.pred_label, scene.gt_label));
}
BENCHMARK(BM_ScoreImageAllAffordances)->Unit(benchmark::kMillisecond);

void BM_ScoreImageRanked(benchmark::State& state) {
  static const EvalImage scene = synthetic_scene(2, true);
  for (auto _ : state) benchmark::DoNotOptimize(score_ranked(scene.prob, scene.gt_rank));
}
BENCHMARK(BM_ScoreImageRanked)->Unit(benchmark::kMillisecond);

// The speed target: the real test side's 7,969 images x 7 affordances, scored by the accumulator with
// state.range(0) threads. The 32 synthetic scenes are reused (the maps are shared, not copied).
void BM_TestSideFMeasure(benchmark::State& state) {
  const auto& pool = scene_pool();
  int maps_scored = 0;
  for (auto _ : state) {
    ProtocolAccumulator accumulator(static_cast<int>(state.range(0)));
    for (int i = 0; i < kTestSideImages; ++i) accumulator.add_image(pool[i % pool.size()]);
    const auto& scores = accumulator.finish();
    benchmark::DoNotOptimize(summarise_fmeasure(scores, false).average);
    maps_scored = 0;
    for (const auto& s : scores) maps_scored += static_cast<int>(std::count_if(
        s.fmeasure.begin(), s.fmeasure.end(), [](const auto& v) { return v.has_value(); }));
  }
  state.counters["images"] = kTestSideImages;
  state.counters["maps_scored"] = maps_scored;
}
BENCHMARK(BM_TestSideFMeasure)
    ->Arg(1)
    ->Arg(2)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->MeasureProcessCPUTime()  // CPU: all threads; wall: what a user waits
    ->UseRealTime();

}  // namespace
}  // namespace affctx::eval

BENCHMARK_MAIN();
