// RPN anchor targets: ignore rules, IoU thresholds, sampling counts and weights.
#include <gtest/gtest.h>

#include <cmath>

#include "layers/anchor_targets.h"
#include "layers/anchors.h"

namespace affctx {
namespace {

int count(const std::vector<int>& labels, int value) {
  int n = 0;
  for (int l : labels) n += (l == value);
  return n;
}

TEST(AnchorTargets, HandMadeCaseFollowsEveryRule) {
  const std::vector<Box> anchors{
      {0, 0, 49, 49},     // 0: the gt box itself -> positive (IoU 1)
      {5, 0, 54, 49},     // 1: IoU 45*50 / (2*2500 - 2250) = 0.818 -> positive
      {0, 0, 24, 49},     // 2: IoU 0.5 -> neither (ignored)
      {60, 60, 89, 89},   // 3: IoU 0 -> negative
      {-1, 0, 48, 49},    // 4: crosses the left border -> ignored despite IoU 0.96
      {70, 10, 99, 40},   // 5: x2 = 99 < 100 inside; IoU 0 -> negative
      {75, 10, 100, 40},  // 6: x2 = 100 crosses the right border -> ignored
  };
  const std::vector<Box> gt{{0, 0, 49, 49}};
  Rng rng(1);
  const AnchorTargets t = compute_anchor_targets(anchors, gt, 100, 100, AnchorTargetOptions(), rng);
  EXPECT_EQ(t.labels, (std::vector<int>{1, 1, -1, 0, -1, 0, -1}));
  EXPECT_EQ(t.num_positive, 2);
  EXPECT_EQ(t.num_negative, 2);
  ASSERT_EQ(t.bbox_targets.shape(), (Shape{7, 4}));
  // Anchor 1 regresses onto the gt box: dx = (25 - 30) / 50, dw = 0.
  EXPECT_NEAR(t.bbox_targets[1 * 4 + 0], -0.1f, 1e-6);
  EXPECT_NEAR(t.bbox_targets[1 * 4 + 2], 0.0f, 1e-6);
  for (int i = 0; i < 7; ++i)
    for (int k = 0; k < 4; ++k) {
      EXPECT_FLOAT_EQ(t.inside_weights[i * 4 + k], t.labels[i] == 1 ? 1.0f : 0.0f) << i;
      EXPECT_FLOAT_EQ(t.outside_weights[i * 4 + k], t.labels[i] >= 0 ? 0.25f : 0.0f) << i;
      if (t.labels[i] != 1) EXPECT_FLOAT_EQ(t.bbox_targets[i * 4 + k], 0.0f) << i;
    }
}

TEST(AnchorTargets, BestAnchorOfEachGtIsPositiveEvenBelowThreshold) {
  const std::vector<Box> anchors{{0, 0, 19, 19}, {0, 0, 9, 9}, {50, 50, 69, 69}};
  // gt overlaps anchor 0 with IoU 0.25 and anchor 1 with 0.0625: anchor 0 is its best.
  const std::vector<Box> gt{{0, 0, 39, 39}};
  Rng rng(1);
  const AnchorTargets t = compute_anchor_targets(anchors, gt, 100, 100, AnchorTargetOptions(), rng);
  EXPECT_EQ(t.labels, (std::vector<int>{1, 0, 0}));
  // A gt box overlapping nothing claims no anchor: the zero-overlap anchors stay negative.
  const AnchorTargets none = compute_anchor_targets(anchors, {{80, 0, 95, 15}}, 100, 100, AnchorTargetOptions(), rng);
  EXPECT_EQ(none.labels, (std::vector<int>{0, 0, 0}));
}

TEST(AnchorTargets, SamplesAtMostBatchWithAtMostHalfPositive) {
  const int fh = 20, fw = 20;
  const std::vector<Box> anchors = shift_anchors(generate_anchors(), fh, fw, 16);
  // Big objects give far more than 128 positives.
  const std::vector<Box> gt{{10, 10, 200, 200}, {150, 100, 300, 310}, {20, 220, 140, 300}};
  Rng rng(7);
  const AnchorTargets t = compute_anchor_targets(anchors, gt, fh * 16, fw * 16, AnchorTargetOptions(), rng);
  const int pos = count(t.labels, 1), neg = count(t.labels, 0);
  EXPECT_EQ(pos, t.num_positive);
  EXPECT_EQ(neg, t.num_negative);
  EXPECT_LE(pos, 128);
  EXPECT_GT(pos, 0);
  EXPECT_EQ(pos + neg, 256);
  float weight_sum = 0;
  for (int64_t i = 0; i < t.outside_weights.numel(); i += 4) weight_sum += t.outside_weights[i];
  EXPECT_NEAR(weight_sum, 1.0f, 1e-4);  // uniform 1/256 over the sampled anchors
  // No sampled anchor crosses the border.
  for (size_t i = 0; i < anchors.size(); ++i) {
    if (t.labels[i] < 0) continue;
    EXPECT_GE(anchors[i][0], 0);
    EXPECT_GE(anchors[i][1], 0);
    EXPECT_LT(anchors[i][2], fw * 16);
    EXPECT_LT(anchors[i][3], fh * 16);
  }
  // The same seed gives the same sample; another seed a different one.
  Rng same(7), other(8);
  EXPECT_EQ(compute_anchor_targets(anchors, gt, fh * 16, fw * 16, AnchorTargetOptions(), same).labels, t.labels);
  EXPECT_NE(compute_anchor_targets(anchors, gt, fh * 16, fw * 16, AnchorTargetOptions(), other).labels, t.labels);
}

TEST(AnchorTargets, PositivesLimitedByFraction) {
  // One big object with more than 8 anchors inside the image at IoU >= 0.3; fg_fraction 0.25 of 32 keeps 8.
  const std::vector<Box> anchors = shift_anchors(generate_anchors(), 12, 12, 16);
  AnchorTargetOptions opt;
  opt.batch_size = 32;
  opt.fg_fraction = 0.25f;
  opt.positive_iou = 0.3f;
  opt.negative_iou = 0.1f;
  const Box gt{8, 8, 180, 180};
  int eligible = 0;
  for (const Box& a : anchors)
    eligible += (a[0] >= 0 && a[1] >= 0 && a[2] < 192 && a[3] < 192 && box_iou(a, gt) >= 0.3f);
  ASSERT_GT(eligible, 8);
  Rng rng(3);
  const AnchorTargets t = compute_anchor_targets(anchors, {gt}, 192, 192, opt, rng);
  EXPECT_EQ(t.num_positive, 8);
  EXPECT_EQ(t.num_positive + t.num_negative, 32);
  opt.batch_size = 256;
  opt.fg_fraction = 0.5f;
  EXPECT_EQ(compute_anchor_targets(anchors, {gt}, 192, 192, opt, rng).num_positive, eligible);
}

TEST(AnchorTargets, NoGtMeansOnlyNegatives) {
  const std::vector<Box> anchors = shift_anchors(generate_anchors(), 10, 10, 16);
  Rng rng(2);
  const AnchorTargets t = compute_anchor_targets(anchors, {}, 160, 160, AnchorTargetOptions(), rng);
  EXPECT_EQ(t.num_positive, 0);
  EXPECT_GT(t.num_negative, 0);
  EXPECT_LE(t.num_negative, 256);
}

}  // namespace
}  // namespace affctx
