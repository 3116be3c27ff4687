// RoIAlign forward and backward at the paper's sizes: a 600 x 800 input gives a 38 x 50 map of 512 channels;
// 36 sampled RoIs in training, up to 1000 proposals at test time, 7 x 7 bins, adaptive sampling.
#include <benchmark/benchmark.h>

#include "core/random.h"
#include "layers/roi_align.h"

namespace affctx {
namespace {

struct Case {
  Tensor features;
  Tensor rois;
};

Case make_case(int channels, int height, int width, int num_rois) {
  Rng rng(1);
  Case c{Tensor({1, channels, height, width}), Tensor({num_rois, 4})};
  for (int64_t i = 0; i < c.features.numel(); ++i) c.features[i] = static_cast<float>(rng.normal());
  const double image_w = width * 16.0, image_h = height * 16.0;
  for (int r = 0; r < num_rois; ++r) {
    const double w = rng.uniform(32, image_w / 2), h = rng.uniform(32, image_h / 2);
    const double x = rng.uniform(0, image_w - w), y = rng.uniform(0, image_h - h);
    c.rois[r * 4 + 0] = static_cast<float>(x);
    c.rois[r * 4 + 1] = static_cast<float>(y);
    c.rois[r * 4 + 2] = static_cast<float>(x + w);
    c.rois[r * 4 + 3] = static_cast<float>(y + h);
  }
  return c;
}

void BM_RoIAlignForward(benchmark::State& state) {
  const int num_rois = static_cast<int>(state.range(0));
  const Case c = make_case(512, 38, 50, num_rois);
  Tensor out({num_rois, 512, 7, 7});
  const RoIAlignOptions opt;
  for (auto _ : state) {
    roi_align_forward_kernel(c.features.data(), 512, 38, 50, c.rois.data(), num_rois, opt, out.data());
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_RoIAlignForward)->Arg(36)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_RoIAlignBackward(benchmark::State& state) {
  const int num_rois = static_cast<int>(state.range(0));
  const Case c = make_case(512, 38, 50, num_rois);
  Tensor grad_out({num_rois, 512, 7, 7}, 1.0f);
  Tensor grad_features({1, 512, 38, 50});
  const RoIAlignOptions opt;
  for (auto _ : state) {
    roi_align_backward_kernel(grad_out.data(), 512, 38, 50, c.rois.data(), num_rois, opt, grad_features.data());
    benchmark::DoNotOptimize(grad_features.data());
  }
}
BENCHMARK(BM_RoIAlignBackward)->Arg(36)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace affctx

BENCHMARK_MAIN();
