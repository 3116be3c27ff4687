// RoIAlign: forward values by hand, gradient checks in double, the accumulate and overwrite contracts.
#include <gtest/gtest.h>

#include "autograd/gradcheck.h"
#include "core/random.h"
#include "layers/roi_align.h"

namespace affctx {
namespace {

// f(c, y, x) = 100 c + 10 y + x: bilinear interpolation reproduces a linear function exactly, so a bin's average
// is the function at the mean of its sample points.
TensorD linear_features(int c, int h, int w) {
  TensorD f({1, c, h, w});
  for (int k = 0; k < c; ++k)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) f[(k * h + y) * w + x] = 100.0 * k + 10.0 * y + x;
  return f;
}

TEST(RoIAlign, ForwardMatchesHandComputedValues) {
  const VariableD features(linear_features(2, 6, 8));
  RoIAlignOptions opt;
  opt.pooled_height = 2;
  opt.pooled_width = 2;
  opt.spatial_scale = 0.5f;  // image pixels are half-size feature pixels
  opt.sampling_ratio = 2;
  // Image box (2, 2, 10, 6) -> feature (1, 1, 5, 3): 4 x 2 region, bins 2 x 1; bin centres x 2, 4 and y 1.5, 2.5.
  const VariableD out = roi_align(features, std::vector<Box>{{2, 2, 10, 6}}, opt);
  ASSERT_EQ(out.shape(), (Shape{1, 2, 2, 2}));
  EXPECT_NEAR(out.value()[0], 15.0 + 2.0, 1e-9);  // c 0, bin (0,0): y 1.5, x 2
  EXPECT_NEAR(out.value()[1], 15.0 + 4.0, 1e-9);  // bin (0,1): x 4
  EXPECT_NEAR(out.value()[2], 25.0 + 2.0, 1e-9);  // bin (1,0): y 2.5
  EXPECT_NEAR(out.value()[7], 100.0 + 25.0 + 4.0, 1e-9);
  // aligned shifts the region by -0.5: centres x 1.5, 3.5 and y 1, 2.
  opt.aligned = true;
  const VariableD shifted = roi_align(features, std::vector<Box>{{2, 2, 10, 6}}, opt);
  EXPECT_NEAR(shifted.value()[0], 10.0 + 1.5, 1e-9);
  EXPECT_NEAR(shifted.value()[3], 20.0 + 3.5, 1e-9);
}

TEST(RoIAlign, SamplesOutsideTheMapClampOrVanish) {
  // 1 x 1 x 2 x 2 map [[1, 2], [3, 4]].
  TensorD f({1, 1, 2, 2});
  for (int i = 0; i < 4; ++i) f[i] = i + 1;
  RoIAlignOptions opt;
  opt.pooled_height = opt.pooled_width = 1;
  opt.spatial_scale = 1.0f;
  opt.sampling_ratio = 1;
  // One sample at (y, x) = (1.5, 1.5): beyond the last pixel but within one, clamps to pixel (1, 1) = 4.
  EXPECT_NEAR(roi_align(VariableD(f), std::vector<Box>{{1, 1, 2, 2}}, opt).value()[0], 4.0, 1e-12);
  // A sample at (-0.5, -0.5) clamps to (0, 0) = 1; one at (-2, -2) is off the map and reads 0.
  EXPECT_NEAR(roi_align(VariableD(f), std::vector<Box>{{-1, -1, 0, 0}}, opt).value()[0], 1.0, 1e-12);
  EXPECT_NEAR(roi_align(VariableD(f), std::vector<Box>{{-3, -3, -1, -1}}, opt).value()[0], 0.0, 1e-12);
  // An interior sample at (0.5, 0.5) averages all four.
  EXPECT_NEAR(roi_align(VariableD(f), std::vector<Box>{{0, 0, 1, 1}}, opt).value()[0], 2.5, 1e-12);
}

TEST(RoIAlign, AdaptiveSamplingUsesCeilOfBinSize) {
  // A 6 x 6 feature-pixel region in 2 x 2 bins -> 3 x 3 samples per bin: on a linear map still the bin centre,
  // but on x^2 the average of the 3 samples differs from any 2-sample grid, which tells the grids apart.
  TensorD f({1, 1, 8, 8});
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) f[y * 8 + x] = x * x;
  RoIAlignOptions opt;
  opt.pooled_height = opt.pooled_width = 2;
  opt.spatial_scale = 1.0f;
  opt.sampling_ratio = 0;
  const VariableD out = roi_align(VariableD(f), std::vector<Box>{{0, 0, 6, 6}}, opt);
  // Bin 0 along x covers [0, 3): samples 0.5, 1.5, 2.5 -> bilinear of x^2 = (0.5 + 2.5 + 6.5) / 3.
  EXPECT_NEAR(out.value()[0], (0.5 + 2.5 + 6.5) / 3.0, 1e-9);
}

void check_gradients(bool aligned, int sampling_ratio) {
  Rng rng(aligned * 10 + sampling_ratio);
  const int c = 3, h = 7, w = 9;
  TensorD features({1, c, h, w});
  for (int64_t i = 0; i < features.numel(); ++i) features[i] = rng.normal();
  // Image pixels at scale 1/4: a map of 28 x 36 pixels. RoIs inside, partly outside, tiny, and overlapping.
  const std::vector<Box> rois{{4, 4, 20, 16}, {-10, -6, 12, 10}, {25, 20, 45, 35}, {8, 9, 9.5f, 10}, {5, 3, 22, 18}};
  RoIAlignOptions opt;
  opt.pooled_height = 3;
  opt.pooled_width = 2;
  opt.spatial_scale = 0.25f;
  opt.sampling_ratio = sampling_ratio;
  opt.aligned = aligned;
  const GradcheckResult r = gradcheck(
      [&](const std::vector<VariableD>& in) { return roi_align(in[0], rois, opt); }, {features});
  EXPECT_TRUE(r.ok) << "aligned " << aligned << " sampling " << sampling_ratio << ": " << r.report;
  EXPECT_GT(r.checked, 0);
}

TEST(RoIAlign, GradcheckNotAlignedAdaptive) { check_gradients(false, 0); }
TEST(RoIAlign, GradcheckNotAlignedRatio2) { check_gradients(false, 2); }
TEST(RoIAlign, GradcheckAlignedAdaptive) { check_gradients(true, 0); }
TEST(RoIAlign, GradcheckAlignedRatio2) { check_gradients(true, 2); }

TEST(RoIAlign, BackwardAccumulatesIntoExistingGradient) {
  Rng rng(3);
  TensorD f({1, 2, 5, 5});
  for (int64_t i = 0; i < f.numel(); ++i) f[i] = rng.normal();
  const VariableD x(f, true);
  RoIAlignOptions opt;
  opt.spatial_scale = 1.0f;
  opt.pooled_height = opt.pooled_width = 2;
  const std::vector<Box> rois{{0, 0, 3, 3}, {1, 1, 4, 4}};
  const TensorD seed({2, 2, 2, 2}, 1.0);
  roi_align(x, rois, opt).backward(seed);
  const TensorD once = x.grad().clone();
  roi_align(x, rois, opt).backward(seed);
  double total = 0;
  for (int64_t i = 0; i < once.numel(); ++i) {
    EXPECT_NEAR(x.grad()[i], 2.0 * once[i], 1e-12);
    total += once[i];
  }
  // Each output's weights sum to 1 (all samples on the map): the gradient mass is the number of outputs.
  EXPECT_NEAR(total, 16.0, 1e-9);
}

TEST(RoIAlign, BackwardKernelOverwritesItsBuffer) {
  const double rois[4] = {0, 0, 3, 3};
  RoIAlignOptions opt;
  opt.spatial_scale = 1.0f;
  opt.pooled_height = opt.pooled_width = 1;
  const double grad_out[1] = {1.0};
  std::vector<double> grad(16, 123.0);  // garbage that must not survive
  roi_align_backward_kernel(grad_out, 1, 4, 4, rois, 1, opt, grad.data());
  double total = 0;
  for (double g : grad) total += g;
  EXPECT_NEAR(total, 1.0, 1e-12);
}

TEST(RoIAlign, FloatAgreesWithDoubleAndTensorRoisWithBoxList) {
  Rng rng(8);
  TensorD fd({1, 4, 10, 12});
  for (int64_t i = 0; i < fd.numel(); ++i) fd[i] = rng.normal();
  const std::vector<Box> rois{{3, 5, 70, 60}, {-20, 10, 40, 200}};
  TensorD rois_tensor({2, 4});
  for (int r = 0; r < 2; ++r)
    for (int k = 0; k < 4; ++k) rois_tensor[r * 4 + k] = rois[r][k];
  const RoIAlignOptions opt;  // 7 x 7, 1/16, adaptive
  const TensorD d = roi_align(VariableD(fd), rois, opt).value();
  const TensorD dt = roi_align(VariableD(fd), rois_tensor, opt).value();
  const Tensor f = roi_align(Variable(fd.cast<float>()), rois, opt).value();
  ASSERT_EQ(f.shape(), (Shape{2, 4, 7, 7}));
  for (int64_t i = 0; i < d.numel(); ++i) {
    EXPECT_DOUBLE_EQ(dt[i], d[i]);
    EXPECT_NEAR(f[i], d[i], 1e-5);
  }
}

TEST(RoIAlign, RejectsBadShapes) {
  EXPECT_THROW(roi_align(VariableD(TensorD({2, 1, 4, 4})), std::vector<Box>{{0, 0, 1, 1}}, RoIAlignOptions()),
               ShapeError);
  EXPECT_THROW(roi_align(VariableD(TensorD({1, 1, 4, 4})), TensorD({2, 3}), RoIAlignOptions()), ShapeError);
}

}  // namespace
}  // namespace affctx
