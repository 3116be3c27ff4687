// model.test_flip: inference averages the maps of the image and of its mirror image, so the result is exactly
// mirror-equivariant (the mirrored image gives the mirrored maps), and the detections are the plain pass's.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "layers/affcontext.h"
#include "tests/small_affcontext.h"

namespace affctx {
namespace {

constexpr int kHeight = 48, kWidth = 64;

AffContextConfig small_config(bool test_flip) {
  // several detections overlap, so the max/min combining is exercised too
  return testing::small_affcontext_config(test_flip);
}

Tensor random_image(uint64_t seed) {
  Tensor image({1, 3, kHeight, kWidth});
  Rng rng(seed);
  for (int64_t i = 0; i < image.numel(); ++i) image[i] = static_cast<float>(rng.uniform(-60, 60));
  return image;
}

Tensor mirrored(const Tensor& image) {
  Tensor out(image.shape());
  for (int64_t row = 0; row < 3 * kHeight; ++row)
    for (int x = 0; x < kWidth; ++x) out[row * kWidth + x] = image[row * kWidth + kWidth - 1 - x];
  return out;
}

cv::Mat flipped(const cv::Mat& m) {
  cv::Mat out;
  cv::flip(m, out, 1);
  return out;
}

// Largest difference between the maps of `image` and the mirrored maps of its mirror image.
double equivariance_error(const AffContext& model, const Tensor& image) {
  const AffordanceMaps plain = model.infer(image, 1.0f, kHeight, kWidth);
  const AffordanceMaps mirror = model.infer(mirrored(image), 1.0f, kHeight, kWidth);
  double error = 0;
  for (int a = 0; a < kNumAffordances; ++a)
    error = std::max(error, cv::norm(plain.probability[a], flipped(mirror.probability[a]), cv::NORM_INF));
  return error;
}

TEST(InferFlip, AveragedMapsAreMirrorEquivariantAndKeepThePlainDetections) {
  Rng init(5);
  const AffContext with_flip(small_config(true), init);
  Rng init_again(5);
  const AffContext without_flip(small_config(false), init_again);  // the same weights
  const Tensor image = random_image(11);

  // An untrained network is not mirror-equivariant by itself; with test_flip its maps are, exactly.
  EXPECT_GT(equivariance_error(without_flip, image), 1e-3);
  EXPECT_EQ(equivariance_error(with_flip, image), 0.0);

  const AffordanceMaps averaged = with_flip.infer(image, 1.0f, kHeight, kWidth);
  const AffordanceMaps plain = without_flip.infer(image, 1.0f, kHeight, kWidth);
  const AffordanceMaps of_mirror = without_flip.infer(mirrored(image), 1.0f, kHeight, kWidth);
  ASSERT_FALSE(plain.detections.empty());
  ASSERT_EQ(averaged.detections.size(), plain.detections.size());
  for (size_t d = 0; d < plain.detections.size(); ++d) {
    EXPECT_EQ(averaged.detections[d].box, plain.detections[d].box);
    EXPECT_EQ(averaged.detections[d].score, plain.detections[d].score);
  }
  // Each probability map is the mean of the plain pass's and the mirrored pass's, mirrored back.
  for (int a = 0; a < kNumAffordances; ++a) {
    cv::Mat expected;
    cv::addWeighted(plain.probability[a], 0.5, flipped(of_mirror.probability[a]), 0.5, 0.0, expected);
    EXPECT_LE(cv::norm(averaged.probability[a], expected, cv::NORM_INF), 1e-6) << "affordance " << a + 1;
  }
  // The label map is the argmax of the averaged maps: where it names an affordance, that map is the largest.
  int labelled = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const int label = averaged.label.at<uint8_t>(y, x);
      if (label == 0) continue;
      ++labelled;
      for (int a = 0; a < kNumAffordances; ++a)
        EXPECT_GE(averaged.probability[label - 1].at<float>(y, x), averaged.probability[a].at<float>(y, x));
    }
  EXPECT_GT(labelled, 0);
}

}  // namespace
}  // namespace affctx
