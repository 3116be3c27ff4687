// The per-affordance and ranked protocols on small fixtures, the legacy averaging switch, and the parallel
// accumulator's equality with a serial run.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <random>

#include "eval/protocol.h"
#include "eval/wfb.h"

namespace affctx::eval {
namespace {

constexpr int kGrasp = 1, kCut = 2, kContain = 4, kWrapGrasp = 7;

cv::Mat label_map(int rows, int cols) { return cv::Mat::zeros(rows, cols, CV_8UC1); }

double wfb_of(const cv::Mat& pred_label, const cv::Mat& gt_label, int a) {
  return *weighted_fmeasure(pred_label == a, gt_label == a);
}

TEST(AffordanceProtocol, ScoresOnlyAffordancesPresentInTheGroundTruth) {
  cv::Mat gt = label_map(30, 40), pred = label_map(30, 40);
  gt(cv::Rect(5, 5, 10, 8)).setTo(kGrasp);
  gt(cv::Rect(20, 10, 12, 9)).setTo(kContain);
  pred(cv::Rect(6, 5, 10, 8)).setTo(kGrasp);
  pred(cv::Rect(20, 12, 12, 9)).setTo(kCut);  // contain predicted as cut: contain scores 0, cut is not scored
  const AffordanceScores s = score_affordances(pred, gt);
  ASSERT_TRUE(s[kGrasp - 1]);
  EXPECT_EQ(*s[kGrasp - 1], wfb_of(pred, gt, kGrasp));
  EXPECT_GT(*s[kGrasp - 1], 0.5);
  ASSERT_TRUE(s[kContain - 1]);
  EXPECT_NEAR(*s[kContain - 1], 0.0, 1e-12);
  for (int a : {2, 3, 5, 6, 7}) EXPECT_FALSE(s[a - 1]) << "affordance " << a;
}

// Two images: A has grasp and contain, B has cut only. Correct: grasp = A's, cut = B's, contain = A's.
// Legacy: the score array is carried across affordances, so cut's mean also takes A's grasp score and contain's
// mean takes B's cut score (B has nothing before cut: NaN, skipped, for grasp).
TEST(AffordanceProtocol, LegacyUmdAveragingCarriesStaleScores) {
  ImageScores a{"A", {}, {}}, b{"B", {}, {}};
  a.fmeasure[kGrasp - 1] = 0.8;
  a.fmeasure[kContain - 1] = 0.4;
  b.fmeasure[kCut - 1] = 0.2;
  const std::vector<ImageScores> images{a, b};

  const ProtocolTable right = summarise_fmeasure(images, false);
  EXPECT_DOUBLE_EQ(*right.per_affordance[kGrasp - 1], 0.8);
  EXPECT_DOUBLE_EQ(*right.per_affordance[kCut - 1], 0.2);
  EXPECT_DOUBLE_EQ(*right.per_affordance[kContain - 1], 0.4);
  EXPECT_FALSE(right.per_affordance[kWrapGrasp - 1]);
  EXPECT_EQ(right.image_counts[kCut - 1], 1);
  EXPECT_DOUBLE_EQ(*right.average, (0.8 + 0.2 + 0.4) / 3);

  const ProtocolTable legacy = summarise_fmeasure(images, true);
  EXPECT_DOUBLE_EQ(*legacy.per_affordance[kGrasp - 1], 0.8);              // B: NaN, skipped
  EXPECT_DOUBLE_EQ(*legacy.per_affordance[kCut - 1], (0.8 + 0.2) / 2);    // A: stale grasp
  EXPECT_DOUBLE_EQ(*legacy.per_affordance[3 - 1], (0.8 + 0.2) / 2);       // scoop: nobody has it, both stale
  EXPECT_DOUBLE_EQ(*legacy.per_affordance[kContain - 1], (0.4 + 0.2) / 2);  // B: stale cut
  EXPECT_DOUBLE_EQ(*legacy.per_affordance[kWrapGrasp - 1], (0.4 + 0.2) / 2);
  EXPECT_EQ(legacy.image_counts[kCut - 1], 2);
  const double legacy_mean = (0.8 + 0.5 + 0.5 + 0.3 + 0.3 + 0.3 + 0.3) / 7;
  EXPECT_NEAR(*legacy.average, legacy_mean, 1e-15);
}

TEST(AffordanceProtocol, SummaryOverImagesIsTheMeanOverImagesContainingTheAffordance) {
  cv::Mat gt1 = label_map(24, 24), gt2 = label_map(24, 24), pred1 = label_map(24, 24), pred2 = label_map(24, 24);
  gt1(cv::Rect(4, 4, 8, 8)).setTo(kGrasp);
  pred1(cv::Rect(5, 4, 8, 8)).setTo(kGrasp);
  gt2(cv::Rect(10, 10, 9, 6)).setTo(kGrasp);
  gt2(cv::Rect(2, 2, 5, 5)).setTo(kCut);
  pred2(cv::Rect(10, 11, 9, 6)).setTo(kGrasp);
  pred2(cv::Rect(2, 2, 5, 5)).setTo(kCut);
  const std::vector<ImageScores> images{{"1", score_affordances(pred1, gt1), {}},
                                        {"2", score_affordances(pred2, gt2), {}}};
  const ProtocolTable t = summarise_fmeasure(images, false);
  EXPECT_DOUBLE_EQ(*t.per_affordance[kGrasp - 1], (wfb_of(pred1, gt1, kGrasp) + wfb_of(pred2, gt2, kGrasp)) / 2);
  EXPECT_NEAR(*t.per_affordance[kCut - 1], 1.0, 1e-12);
  EXPECT_EQ(t.image_counts[kGrasp - 1], 2);
  EXPECT_EQ(t.image_counts[kCut - 1], 1);
  EXPECT_DOUBLE_EQ(*t.average, (*t.per_affordance[kGrasp - 1] + *t.per_affordance[kCut - 1]) / 2);
}

TEST(AffordanceProtocol, RejectsMismatchedMaps) {
  EXPECT_THROW(score_affordances(label_map(5, 6), label_map(6, 5)), std::invalid_argument);
  EXPECT_THROW(score_affordances(cv::Mat::zeros(5, 5, CV_32FC1), label_map(5, 5)), std::invalid_argument);
}

std::vector<cv::Mat> zero_maps(int rows, int cols, int type) {
  std::vector<cv::Mat> maps;
  for (int a = 0; a < kNumAffordances; ++a) maps.push_back(cv::Mat::zeros(rows, cols, type));
  return maps;
}

TEST(RankedProtocol, WeightsRanksAsTheReferenceWithoutRenormalising) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto prob = zero_maps(26, 30, CV_32FC1);
  auto rank = zero_maps(26, 30, CV_8UC1);
  for (int y = 0; y < 26; ++y)
    for (int x = 0; x < 30; ++x) prob[kGrasp - 1].at<float>(y, x) = u(rng);
  rank[kGrasp - 1](cv::Rect(4, 4, 8, 6)).setTo(1);
  rank[kGrasp - 1](cv::Rect(14, 12, 9, 7)).setTo(3);  // rank 2 absent: contributes 0
  rank[kContain - 1](cv::Rect(20, 14, 4, 4)).setTo(2);  // contain: rank 2 only, empty prediction
  const AffordanceScores s = score_ranked(prob, rank);

  // ω_r = 2^-r / Σ_{r=1..9} 2^-r, written out: Σ = 511/512.
  const double w1 = 0.5 / (511.0 / 512.0), w2 = 0.25 / (511.0 / 512.0), w3 = 0.125 / (511.0 / 512.0);
  const double expected = w1 * *weighted_fmeasure(prob[0], rank[0] == 1) +
                          w3 * *weighted_fmeasure(prob[0], rank[0] == 3);
  ASSERT_TRUE(s[kGrasp - 1]);
  EXPECT_NEAR(*s[kGrasp - 1], expected, 1e-15);
  ASSERT_TRUE(s[kContain - 1]);
  EXPECT_NEAR(*s[kContain - 1], w2 * 0.0, 1e-12);
  EXPECT_FALSE(s[kCut - 1]);

  // A perfect map of a single top-ranked region scores ω_1 only, not 1: the weights are not renormalised.
  auto perfect = zero_maps(26, 30, CV_32FC1);
  rank[kGrasp - 1].setTo(0);
  rank[kGrasp - 1](cv::Rect(4, 4, 8, 6)).setTo(1);
  perfect[kGrasp - 1](cv::Rect(4, 4, 8, 6)).setTo(1.0f);
  EXPECT_NEAR(*score_ranked(perfect, rank)[kGrasp - 1], w1, 1e-12);
}

TEST(RankedProtocol, SummaryIsTheMeanOverImagesWhereTheAffordanceIsPresent) {
  ImageScores a{"A", {}, {}}, b{"B", {}, {}};
  a.ranked[kGrasp - 1] = 0.3;
  b.ranked[kGrasp - 1] = 0.1;
  b.ranked[kWrapGrasp - 1] = 0.5;
  const ProtocolTable t = summarise_ranked({a, b});
  EXPECT_DOUBLE_EQ(*t.per_affordance[kGrasp - 1], 0.2);
  EXPECT_DOUBLE_EQ(*t.per_affordance[kWrapGrasp - 1], 0.5);
  EXPECT_EQ(t.image_counts[kWrapGrasp - 1], 1);
  EXPECT_DOUBLE_EQ(*t.average, 0.35);
}

// Random scenes with every affordance: a row of parts, shifted a little in the prediction.
EvalImage random_scene(int index, std::mt19937& rng, bool ranked) {
  const int rows = 48, cols = 64;
  std::uniform_int_distribution<int> shift(-2, 2), width(3, 8);
  EvalImage image;
  image.id = "scene_" + std::to_string(index);
  image.gt_label = label_map(rows, cols);
  image.pred_label = label_map(rows, cols);
  int x = 1;
  for (int a = 1; a <= kNumAffordances && x < cols - 8; ++a) {
    if ((index + a) % 3 == 0) continue;  // leave some affordances out of some images
    const int w = width(rng);
    image.gt_label(cv::Rect(x, 10, w, 20)).setTo(a);
    image.pred_label(cv::Rect(std::clamp(x + shift(rng), 0, cols - w), 10 + shift(rng) + 2, w, 20)).setTo(a);
    x += w;
  }
  if (ranked) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    image.prob = zero_maps(rows, cols, CV_32FC1);
    image.gt_rank = zero_maps(rows, cols, CV_8UC1);
    for (int a = 1; a <= kNumAffordances; ++a) {
      for (int y = 0; y < rows; ++y)
        for (int xx = 0; xx < cols; ++xx) image.prob[a - 1].at<float>(y, xx) = u(rng);
      image.gt_rank[a - 1].setTo(1 + (a + index) % 4, image.gt_label == a);
      image.gt_rank[a - 1].setTo(5, image.gt_label == (a % kNumAffordances) + 1);
    }
  }
  return image;
}

TEST(ProtocolAccumulator, ParallelBatchesEqualASerialRunBitForBit) {
  std::mt19937 rng(3);
  std::vector<EvalImage> images;
  for (int i = 0; i < 13; ++i) images.push_back(random_scene(i, rng, i % 2 == 0));
  ProtocolAccumulator serial(1, 1), parallel(2, 5);
  for (const auto& image : images) {
    EvalImage copy = image;  // shallow copies share the pixels, which is fine: scoring only reads them
    serial.add_image(copy);
    parallel.add_image(image);
  }
  const auto& s = serial.finish();
  const auto& p = parallel.finish();
  ASSERT_EQ(s.size(), images.size());
  ASSERT_EQ(p.size(), images.size());
  int scored = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    EXPECT_EQ(s[i].id, images[i].id);
    EXPECT_EQ(p[i].id, images[i].id);
    for (int a = 0; a < kNumAffordances; ++a) {
      EXPECT_EQ(s[i].fmeasure[a].has_value(), p[i].fmeasure[a].has_value());
      if (s[i].fmeasure[a]) {
        EXPECT_EQ(*s[i].fmeasure[a], *p[i].fmeasure[a]);
        ++scored;
      }
      EXPECT_EQ(s[i].ranked[a].has_value(), p[i].ranked[a].has_value());
      if (s[i].ranked[a]) {
        EXPECT_EQ(*s[i].ranked[a], *p[i].ranked[a]);
      }
    }
    EXPECT_EQ(s[i].fmeasure, score_affordances(images[i].pred_label, images[i].gt_label));
  }
  EXPECT_GT(scored, 40);
  EXPECT_EQ(summarise_fmeasure(s, false).average, summarise_fmeasure(p, false).average);
  EXPECT_EQ(summarise_ranked(s).average, summarise_ranked(p).average);
}

TEST(ProtocolAccumulator, BadImageIsRejectedWithItsName) {
  ProtocolAccumulator acc(1, 4);
  EvalImage image{"cup_01_00000001", label_map(10, 12), label_map(10, 13), {}, {}};
  try {
    acc.add_image(image);
    FAIL() << "mismatched sizes accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cup_01_00000001"), std::string::npos) << e.what();
  }
  EvalImage half_ranked{"x", label_map(10, 12), label_map(10, 12), zero_maps(10, 12, CV_32FC1), {}};
  EXPECT_THROW(acc.add_image(half_ranked), std::invalid_argument);
  // A probability outside [0, 1] is found while scoring, and the image is named.
  EvalImage bad = {"bowl_02_00000007", label_map(10, 12), label_map(10, 12), zero_maps(10, 12, CV_32FC1),
                   zero_maps(10, 12, CV_8UC1)};
  bad.gt_rank[0].at<uint8_t>(3, 3) = 1;
  bad.prob[0].at<float>(2, 2) = 2.0f;
  acc.add_image(bad);
  try {
    acc.finish();
    FAIL() << "probability 2 accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bowl_02_00000007"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace affctx::eval
