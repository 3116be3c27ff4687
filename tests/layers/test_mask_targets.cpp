// Mask targets on hand-made label and rank maps.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "layers/mask_targets.h"

namespace affctx {
namespace {

// 12 x 16 map: an object box [4,2,11,9] whose left half is affordance 1 and right half affordance 3; a second
// object's affordance 5 at [12..15] x [2..9], just right of the first object's box; one ignore pixel.
cv::Mat make_label_map() {
  cv::Mat m(12, 16, CV_8UC1, cv::Scalar(0));
  m(cv::Rect(4, 2, 4, 8)).setTo(1);
  m(cv::Rect(8, 2, 4, 8)).setTo(3);
  m(cv::Rect(12, 2, 4, 8)).setTo(5);
  m.at<uint8_t>(2, 4) = 255;
  return m;
}

TEST(MaskTargets, CropsToRoiAndResizesByNearestNeighbour) {
  const cv::Mat map = make_label_map();
  // The RoI is exactly the object box (8 x 8 pixels); mask 4 x 4 takes every second pixel (crop 0, 2, 4, 6:
  // a mask pixel's centre falls halfway between two crop pixels and the tie goes to the lower one).
  const std::vector<int> labels = compute_mask_labels(map, {{4, 2, 11, 9}}, {{4, 2, 11, 9}}, 4);
  ASSERT_EQ(labels.size(), 16u);
  const std::vector<int> want{-1, 1, 3, 3,  // (y 2, x 4) is the ignore pixel
                              1, 1, 3, 3,
                              1, 1, 3, 3,
                              1, 1, 3, 3};
  EXPECT_EQ(labels, want);
}

TEST(MaskTargets, PixelsOutsideTheObjectBoxAreBackground) {
  const cv::Mat map = make_label_map();
  // RoI [8,2,15,9] spans the right half of the object and the neighbour's affordance 5; the object box ends at
  // x = 11, so the neighbour's pixels become background. Mask 8 x 8 = 1:1.
  const std::vector<int> labels = compute_mask_labels(map, {{8, 2, 15, 9}}, {{4, 2, 11, 9}}, 8);
  ASSERT_EQ(labels.size(), 64u);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) EXPECT_EQ(labels[y * 8 + x], x < 4 ? 3 : 0) << "y " << y << " x " << x;
  // Upsampling a 2 x 2 crop to 4 x 4 repeats each pixel in a 2 x 2 block; two RoIs stack in order.
  const std::vector<int> two = compute_mask_labels(map, {{7, 2, 8, 3}, {0, 0, 1, 1}}, {{4, 2, 11, 9}, {0, 0, 1, 1}}, 4);
  ASSERT_EQ(two.size(), 32u);
  const std::vector<int> first{1, 1, 3, 3, 1, 1, 3, 3, 1, 1, 3, 3, 1, 1, 3, 3};
  EXPECT_EQ(std::vector<int>(two.begin(), two.begin() + 16), first);
  for (int i = 16; i < 32; ++i) EXPECT_EQ(two[i], 0);
}

TEST(MaskTargets, WithIgnoreOutsideBoxThePixelsOutsideTheObjectBoxAreIgnoredAsInThePublicCode) {
  const cv::Mat map = make_label_map();
  const std::vector<int> labels = compute_mask_labels(map, {{8, 2, 15, 9}}, {{4, 2, 11, 9}}, 8, true);
  ASSERT_EQ(labels.size(), 64u);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) EXPECT_EQ(labels[y * 8 + x], x < 4 ? 3 : -1) << y << "," << x;
  // Ranked targets: the same pixels get all-zero distributions (soft_cross_entropy skips them).
  std::vector<cv::Mat> ranks(7);
  for (cv::Mat& r : ranks) r = cv::Mat(12, 16, CV_8UC1, cv::Scalar(0));
  ranks[4](cv::Rect(12, 2, 4, 8)).setTo(1);  // the neighbour's affordance 5, outside the object box
  const Tensor t = compute_ranked_mask_targets(ranks, {{8, 2, 15, 9}}, {{4, 2, 11, 9}}, 8, true);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      float sum = 0;
      for (int c = 0; c < 8; ++c) sum += t.data()[(c * 8 + y) * 8 + x];
      EXPECT_FLOAT_EQ(sum, x < 4 ? 1.0f : 0.0f) << y << "," << x;
    }
}

TEST(MaskTargets, RejectsBadMapsAndValues) {
  cv::Mat bad = make_label_map();
  bad.at<uint8_t>(5, 6) = 9;
  EXPECT_THROW(compute_mask_labels(bad, {{4, 2, 11, 9}}, {{4, 2, 11, 9}}, 8), std::invalid_argument);
  EXPECT_THROW(compute_mask_labels(cv::Mat(), {{0, 0, 1, 1}}, {{0, 0, 1, 1}}, 4), std::invalid_argument);
  EXPECT_THROW(compute_mask_labels(make_label_map(), {{0, 0, 1, 1}}, {}, 4), std::invalid_argument);
  cv::Mat wrong_type(12, 16, CV_32F, cv::Scalar(0));
  EXPECT_THROW(compute_mask_labels(wrong_type, {{0, 0, 1, 1}}, {{0, 0, 1, 1}}, 4), std::invalid_argument);
}

TEST(MaskTargets, RankedTargetsWeighRanksByPowersOfTwo) {
  // 4 x 4 image, object box = whole image but for column 3. Pixel (0,0): affordance 2 rank 1, affordance 4
  // rank 2 -> 2/3 and 1/3. Pixel (0,1): affordance 7 rank 1 only -> 1. Pixel (0,2): nothing -> background.
  // Pixel (1,0): ignore. Column 3 has affordance 1 but lies outside the object box -> background.
  std::vector<cv::Mat> ranks(7);
  for (cv::Mat& r : ranks) r = cv::Mat(4, 4, CV_8UC1, cv::Scalar(0));
  ranks[1].at<uint8_t>(0, 0) = 1;
  ranks[3].at<uint8_t>(0, 0) = 2;
  ranks[6].at<uint8_t>(0, 1) = 1;
  ranks[2].at<uint8_t>(1, 0) = 255;
  ranks[0].col(3).setTo(1);
  const Tensor t = compute_ranked_mask_targets(ranks, {{0, 0, 3, 3}}, {{0, 0, 2, 3}}, 4);
  ASSERT_EQ(t.shape(), (Shape{1, 8, 4, 4}));
  auto at = [&](int c, int y, int x) { return t[(c * 4 + y) * 4 + x]; };
  EXPECT_NEAR(at(2, 0, 0), 2.0f / 3.0f, 1e-6);
  EXPECT_NEAR(at(4, 0, 0), 1.0f / 3.0f, 1e-6);
  EXPECT_FLOAT_EQ(at(0, 0, 0), 0.0f);
  EXPECT_FLOAT_EQ(at(7, 0, 1), 1.0f);
  EXPECT_FLOAT_EQ(at(0, 0, 2), 1.0f);
  for (int c = 0; c < 8; ++c) EXPECT_FLOAT_EQ(at(c, 1, 0), 0.0f) << "ignored pixel, channel " << c;
  for (int y = 0; y < 4; ++y) {
    EXPECT_FLOAT_EQ(at(0, y, 3), 1.0f);
    EXPECT_FLOAT_EQ(at(1, y, 3), 0.0f);
  }
  // Every pixel but the ignored one sums to 1.
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      float sum = 0;
      for (int c = 0; c < 8; ++c) sum += at(c, y, x);
      EXPECT_NEAR(sum, (y == 1 && x == 0) ? 0.0f : 1.0f, 1e-6) << y << "," << x;
    }
  EXPECT_THROW(compute_ranked_mask_targets(std::vector<cv::Mat>(ranks.begin(), ranks.begin() + 6), {{0, 0, 3, 3}},
                                           {{0, 0, 3, 3}}, 4),
               std::invalid_argument);
}

}  // namespace
}  // namespace affctx
