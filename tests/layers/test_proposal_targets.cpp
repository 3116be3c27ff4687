// RoI sampling for the second stage: counts, fractions, IoU rules, targets, and the short-supply rules.
#include <gtest/gtest.h>

#include <set>

#include "layers/proposal_targets.h"

namespace affctx {
namespace {

// Proposals for the gt box kGt: `fg` of them with IoU >= 0.9 (5 distinct boxes, repeated), then `bg` distinct
// ones with IoU 0.
std::vector<Box> make_proposals(int fg, int bg) {
  std::vector<Box> p;
  for (int i = 0; i < fg; ++i) p.push_back({static_cast<float>(i % 5), 0, 99.0f + i % 5, 99});  // IoU >= 0.9
  for (int i = 0; i < bg; ++i) p.push_back({150.0f + i, 150, 200.0f + i, 200});                // IoU 0
  return p;
}

const std::vector<Box> kGt{{0, 0, 99, 99}};

TEST(ProposalTargets, CountsFractionsAndOrder) {
  ProposalTargetOptions opt;  // 36 RoIs, 25% foreground
  Rng rng(11);
  const ProposalTargets t = sample_rois(make_proposals(40, 100), kGt, opt, rng);
  ASSERT_EQ(t.rois.size(), 36u);
  EXPECT_EQ(t.num_fg, 9);
  for (int i = 0; i < 36; ++i) {
    EXPECT_EQ(t.labels[i], i < 9 ? 1 : 0) << i;
    EXPECT_EQ(t.gt_index[i], i < 9 ? 0 : -1) << i;
    const float iou = box_iou(t.rois[i], kGt[0]);
    if (i < 9) EXPECT_GE(iou, 0.5f); else EXPECT_LT(iou, 0.5f);
  }
  // Enough of each: no RoI is drawn twice.
  std::set<std::array<float, 4>> distinct(t.rois.begin() + 9, t.rois.end());
  EXPECT_EQ(distinct.size(), 27u);
}

TEST(ProposalTargets, RegressionTargetsAreNormalisedInBothLayouts) {
  ProposalTargetOptions opt;
  Rng rng(1);
  // One fg proposal shifted by 10 px (IoU 0.82), plus the gt box appended itself.
  const ProposalTargets t = sample_rois({{10, 0, 109, 99}, {300, 300, 340, 340}}, kGt, opt, rng);
  ASSERT_EQ(t.rois.size(), 36u);
  EXPECT_EQ(t.num_fg, 2);  // the proposal and the gt box
  ASSERT_EQ(t.bbox_targets.shape(), (Shape{36, 8}));
  ASSERT_EQ(t.bbox_targets_agnostic.shape(), (Shape{36, 4}));
  for (int i = 0; i < t.num_fg; ++i) {
    const BoxDelta want = opt.normalization.normalize(encode_box(t.rois[i], kGt[0]));
    for (int k = 0; k < 4; ++k) {
      EXPECT_FLOAT_EQ(t.bbox_targets[i * 8 + k], 0.0f);
      EXPECT_FLOAT_EQ(t.bbox_inside_weights[i * 8 + k], 0.0f);
      EXPECT_NEAR(t.bbox_targets[i * 8 + 4 + k], want[k], 1e-6);
      EXPECT_FLOAT_EQ(t.bbox_inside_weights[i * 8 + 4 + k], 1.0f);
      EXPECT_FLOAT_EQ(t.bbox_outside_weights[i * 8 + 4 + k], 1.0f);
      EXPECT_NEAR(t.bbox_targets_agnostic[i * 4 + k], want[k], 1e-6);
      EXPECT_FLOAT_EQ(t.bbox_inside_weights_agnostic[i * 4 + k], 1.0f);
    }
  }
  // The shifted proposal's dx = -10/100 = -0.1, normalised by 0.1 -> -1.
  bool saw_shifted = false;
  for (int i = 0; i < t.num_fg; ++i)
    if (t.rois[i][0] == 10.0f) {
      saw_shifted = true;
      EXPECT_NEAR(t.bbox_targets[i * 8 + 4], -1.0f, 1e-5);
    }
  EXPECT_TRUE(saw_shifted);
  for (int i = t.num_fg; i < 36; ++i)
    for (int k = 0; k < 8; ++k) {
      EXPECT_FLOAT_EQ(t.bbox_targets[i * 8 + k], 0.0f);
      EXPECT_FLOAT_EQ(t.bbox_inside_weights[i * 8 + k], 0.0f);
    }
}

TEST(ProposalTargets, ShortBackgroundIsDrawnWithReplacement) {
  Rng rng(4);
  // 40 fg candidates (+ gt), 3 bg: fg takes its 9, bg fills 27 from 3 boxes.
  const ProposalTargets t = sample_rois(make_proposals(40, 3), kGt, ProposalTargetOptions(), rng);
  ASSERT_EQ(t.rois.size(), 36u);
  EXPECT_EQ(t.num_fg, 9);
  std::set<std::array<float, 4>> distinct(t.rois.begin() + 9, t.rois.end());
  EXPECT_LE(distinct.size(), 3u);
}

TEST(ProposalTargets, NoBackgroundMeansForegroundFillsTheBatch) {
  Rng rng(4);
  const ProposalTargets t = sample_rois(make_proposals(5, 0), kGt, ProposalTargetOptions(), rng);
  ASSERT_EQ(t.rois.size(), 36u);
  EXPECT_EQ(t.num_fg, 36);
  for (int l : t.labels) EXPECT_EQ(l, 1);
}

TEST(ProposalTargets, NoGtMeansAllBackgroundAndBgRangeIsRespected) {
  Rng rng(4);
  const ProposalTargets none = sample_rois(make_proposals(0, 50), {}, ProposalTargetOptions(), rng);
  ASSERT_EQ(none.rois.size(), 36u);
  EXPECT_EQ(none.num_fg, 0);
  // With bg_iou_lo 0.1, the zero-overlap proposals are not background; only the gt-overlapping one is.
  ProposalTargetOptions opt;
  opt.bg_iou_lo = 0.1f;
  std::vector<Box> props = make_proposals(0, 20);
  props.push_back({0, 0, 49, 99});  // IoU 0.5 with the gt: foreground at fg_iou 0.5
  props.push_back({0, 0, 29, 99});  // IoU 0.3: background in [0.1, 0.5)
  const ProposalTargets t = sample_rois(props, kGt, opt, rng);
  ASSERT_EQ(t.rois.size(), 36u);
  EXPECT_EQ(t.num_fg, 2);  // the IoU 0.5 proposal and the gt box
  for (int i = t.num_fg; i < 36; ++i) EXPECT_FLOAT_EQ(t.rois[i][2], 29.0f);
  EXPECT_TRUE(sample_rois({}, {}, ProposalTargetOptions(), rng).rois.empty());
}

TEST(ProposalTargets, GathersPerGtRowsAndBoxesForForeground) {
  const std::vector<Box> gt{{0, 0, 99, 99}, {200, 200, 299, 299}};
  std::vector<Box> props = make_proposals(3, 30);
  props.push_back({205, 200, 299, 299});  // matches gt 1
  Rng rng(6);
  const ProposalTargets t = sample_rois(props, gt, ProposalTargetOptions(), rng);
  ASSERT_GT(t.num_fg, 0);
  Tensor attributes({2, 7});
  for (int k = 0; k < 7; ++k) attributes[7 + k] = 1.0f;  // gt 1 has every affordance, gt 0 none
  const Tensor fg_attributes = gather_foreground_rows(t, attributes);
  ASSERT_EQ(fg_attributes.shape(), (Shape{t.num_fg, 7}));
  const std::vector<Box> rois = foreground_rois(t), boxes = foreground_gt_boxes(t, gt);
  ASSERT_EQ(rois.size(), static_cast<size_t>(t.num_fg));
  ASSERT_EQ(boxes.size(), rois.size());
  bool saw_both[2] = {false, false};
  for (int i = 0; i < t.num_fg; ++i) {
    const int g = t.gt_index[i];
    saw_both[g] = true;
    EXPECT_EQ(boxes[i], gt[g]);
    EXPECT_GE(box_iou(rois[i], gt[g]), 0.5f);
    for (int k = 0; k < 7; ++k) EXPECT_FLOAT_EQ(fg_attributes[i * 7 + k], g == 1 ? 1.0f : 0.0f);
  }
  EXPECT_TRUE(saw_both[0] && saw_both[1]);
  EXPECT_THROW(gather_foreground_rows(t, Tensor({1, 7})), ShapeError);
}

}  // namespace
}  // namespace affctx
