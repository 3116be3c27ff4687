// WFb against hand-computed values and against a slow, literal transcription of the reference MATLAB code.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "eval/wfb.h"

namespace affctx::eval {
namespace {

// ---- the independent computation: the reference WFb.m, line by line, brute force everywhere ----

// [Dst, IDX] = bwdist(GT): brute-force nearest GT pixel (ties: the first in row-major order).
void brute_force_nearest(const cv::Mat& gt, std::vector<double>& dist, std::vector<int>& idx) {
  const int rows = gt.rows, cols = gt.cols;
  dist.assign(rows * cols, std::numeric_limits<double>::infinity());
  idx.assign(rows * cols, -1);
  for (int p = 0; p < rows * cols; ++p) {
    long best = std::numeric_limits<long>::max();
    for (int q = 0; q < rows * cols; ++q) {
      if (!gt.at<uint8_t>(q / cols, q % cols)) continue;
      const long dy = p / cols - q / cols, dx = p % cols - q % cols;
      if (dy * dy + dx * dx < best) {
        best = dy * dy + dx * dx;
        idx[p] = q;
      }
    }
    if (idx[p] >= 0) dist[p] = std::sqrt(static_cast<double>(best));
  }
}

double reference_wfb(const cv::Mat& fg64, const cv::Mat& gt) {
  const int rows = gt.rows, cols = gt.cols, n = rows * cols;
  auto FG = [&](int p) { return fg64.at<double>(p / cols, p % cols); };
  auto GT = [&](int p) { return gt.at<uint8_t>(p / cols, p % cols) != 0; };
  std::vector<double> E(n), Et(n), EA(n, 0.0), MIN_E_EA(n), B(n), Ew(n);
  for (int p = 0; p < n; ++p) E[p] = std::abs(FG(p) - (GT(p) ? 1.0 : 0.0));
  std::vector<double> Dst;
  std::vector<int> IDX;
  brute_force_nearest(gt, Dst, IDX);
  for (int p = 0; p < n; ++p) Et[p] = GT(p) ? E[p] : E[IDX[p]];
  // K = fspecial('gaussian', 7, 5); EA = imfilter(Et, K) (correlation, zero padding, same size).
  double K[7][7], ksum = 0.0;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) ksum += K[i][j] = std::exp(-((i - 3.0) * (i - 3.0) + (j - 3.0) * (j - 3.0)) / 50.0);
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) K[i][j] /= ksum;
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      for (int i = 0; i < 7; ++i)
        for (int j = 0; j < 7; ++j) {
          const int yy = y + i - 3, xx = x + j - 3;
          if (yy >= 0 && yy < rows && xx >= 0 && xx < cols) EA[y * cols + x] += K[i][j] * Et[yy * cols + xx];
        }
  for (int p = 0; p < n; ++p) MIN_E_EA[p] = (GT(p) && EA[p] < E[p]) ? EA[p] : E[p];
  for (int p = 0; p < n; ++p) B[p] = GT(p) ? 1.0 : 2.0 - std::exp(std::log(1 - 0.5) / 5 * Dst[p]);
  for (int p = 0; p < n; ++p) Ew[p] = MIN_E_EA[p] * B[p];
  double gt_sum = 0, ew_gt = 0, ew_not_gt = 0;
  for (int p = 0; p < n; ++p) {
    if (GT(p)) {
      gt_sum += 1;
      ew_gt += Ew[p];
    } else {
      ew_not_gt += Ew[p];
    }
  }
  const double eps = std::numeric_limits<double>::epsilon();
  const double TPw = gt_sum - ew_gt, FPw = ew_not_gt;
  const double R = 1 - ew_gt / gt_sum, P = TPw / (eps + TPw + FPw);
  return 2 * R * P / (eps + R + P);
}

cv::Mat random_unit_map(int rows, int cols, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  cv::Mat m(rows, cols, CV_64FC1);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) m.at<double>(y, x) = u(rng);
  return m;
}

cv::Mat rectangle_mask(int rows, int cols, cv::Rect r) {
  cv::Mat m = cv::Mat::zeros(rows, cols, CV_8UC1);
  m(r).setTo(1);
  return m;
}

// ---- the distance transform ----

TEST(NearestForeground, MatchesBruteForceOnRandomMaps) {
  std::mt19937 rng(7);
  const int sizes[][2] = {{1, 1}, {1, 17}, {13, 1}, {9, 9}, {17, 23}, {31, 12}};
  for (const auto& size : sizes) {
    for (double density : {0.01, 0.1, 0.5, 0.95}) {
      std::bernoulli_distribution on(density);
      cv::Mat mask = cv::Mat::zeros(size[0], size[1], CV_8UC1);
      for (int y = 0; y < mask.rows; ++y)
        for (int x = 0; x < mask.cols; ++x) mask.at<uint8_t>(y, x) = on(rng) ? 255 : 0;
      mask.at<uint8_t>(size[0] / 2, size[1] / 3) = 1;  // never empty
      std::vector<double> dist;
      std::vector<int> idx;
      brute_force_nearest(mask, dist, idx);
      const NearestForeground nf = nearest_foreground(mask);
      for (int p = 0; p < mask.rows * mask.cols; ++p) {
        const int y = p / mask.cols, x = p % mask.cols;
        const int sq = nf.squared_distance.at<int32_t>(y, x);
        ASSERT_EQ(sq, std::lround(dist[p] * dist[p])) << "pixel " << y << "," << x;
        const int q = nf.nearest.at<int32_t>(y, x);
        ASSERT_GE(q, 0);
        ASSERT_TRUE(mask.at<uint8_t>(q / mask.cols, q % mask.cols)) << "nearest is not foreground";
        const int dy = y - q / mask.cols, dx = x - q % mask.cols;
        ASSERT_EQ(dy * dy + dx * dx, sq) << "nearest pixel is not at the distance";
        if (mask.at<uint8_t>(y, x)) {
          ASSERT_EQ(q, p) << "a foreground pixel is its own nearest";
        }
      }
    }
  }
}

TEST(NearestForeground, EmptyMaskHasNoNearestPixel) {
  const NearestForeground nf = nearest_foreground(cv::Mat::zeros(4, 5, CV_8UC1));
  EXPECT_EQ(cv::countNonZero(nf.nearest == -1), 20);
  EXPECT_EQ(cv::countNonZero(nf.squared_distance == -1), 20);
}

// ---- hand-computable values ----

TEST(WeightedFMeasure, PerfectPredictionScoresOne) {
  const cv::Mat gt = rectangle_mask(40, 50, {10, 12, 15, 9});
  EXPECT_NEAR(*weighted_fmeasure(gt, gt), 1.0, 1e-12);
  cv::Mat fg;
  gt.convertTo(fg, CV_32FC1);
  EXPECT_NEAR(*weighted_fmeasure(fg, gt), 1.0, 1e-12);
}

TEST(WeightedFMeasure, EmptyPredictionScoresZero) {
  const cv::Mat gt = rectangle_mask(40, 50, {10, 12, 15, 9});
  EXPECT_NEAR(*weighted_fmeasure(cv::Mat::zeros(40, 50, CV_8UC1), gt), 0.0, 1e-12);
  EXPECT_NEAR(*weighted_fmeasure(cv::Mat::zeros(40, 50, CV_64FC1), gt), 0.0, 1e-12);
}

TEST(WeightedFMeasure, OneFalsePositiveFiveAwayByHand) {
  // GT: a 3x3 square; FG = GT plus one pixel 5 columns right of the square. Inside the GT every error is 0, so
  // R = 1; the stray pixel costs B = 2 - exp(ln(0.5)/5 * 5) = 1.5, so P = 9 / 10.5 = 6/7 and Q = 12/13.
  const cv::Mat gt = rectangle_mask(21, 21, {9, 9, 3, 3});
  cv::Mat fg = gt.clone();
  fg.at<uint8_t>(10, 16) = 1;  // nearest GT pixel (10, 11): distance 5
  EXPECT_NEAR(*weighted_fmeasure(fg, gt), 12.0 / 13.0, 1e-12);
}

TEST(WeightedFMeasure, HalfConfidenceInsideByHand) {
  // FG = 0.5 on a 3x3 GT far from the border, 0 elsewhere: E = Et = EA = 0.5 around the GT, so Σ_GT Ew = 4.5,
  // R = 0.5, FPw = 0, P = 1 and Q = 2 * 0.5 / 1.5 = 2/3.
  const cv::Mat gt = rectangle_mask(21, 21, {9, 9, 3, 3});
  cv::Mat fg;
  gt.convertTo(fg, CV_64FC1, 0.5);
  EXPECT_NEAR(*weighted_fmeasure(fg, gt), 2.0 / 3.0, 1e-12);
}

// ---- against the independent computation (maps chosen so that ties in the nearest pixel cannot matter) ----

TEST(WeightedFMeasure, ContinuousMapMatchesReferenceOnRectangleGt) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 4; ++trial) {
    // The nearest pixel of an axis-aligned rectangle is unique: clamp the coordinates.
    const cv::Mat gt = rectangle_mask(23, 29, {5 + trial, 4, 9, 6 + trial});
    const cv::Mat fg = random_unit_map(23, 29, rng);
    EXPECT_NEAR(*weighted_fmeasure(fg, gt), reference_wfb(fg, gt), 1e-12);
  }
}

TEST(WeightedFMeasure, IrregularGtMatchesReferenceWhenFgIsConstantOnGt) {
  // FG constant on the GT makes E(IDX) the same for every tied nearest pixel.
  std::mt19937 rng(13);
  std::bernoulli_distribution on(0.2);
  for (int trial = 0; trial < 4; ++trial) {
    cv::Mat gt = cv::Mat::zeros(19, 26, CV_8UC1);
    for (int y = 0; y < gt.rows; ++y)
      for (int x = 0; x < gt.cols; ++x) gt.at<uint8_t>(y, x) = on(rng);
    cv::Mat fg = random_unit_map(19, 26, rng);
    fg.setTo(0.25 * trial, gt);
    EXPECT_NEAR(*weighted_fmeasure(fg, gt), reference_wfb(fg, gt), 1e-12);
  }
}

TEST(WeightedFMeasure, BinaryPredictionMatchesReference) {
  std::mt19937 rng(17);
  std::bernoulli_distribution on(0.3);
  const cv::Mat gt = rectangle_mask(20, 24, {6, 5, 10, 8});
  cv::Mat pred = cv::Mat::zeros(20, 24, CV_8UC1);
  for (int y = 0; y < pred.rows; ++y)
    for (int x = 0; x < pred.cols; ++x) pred.at<uint8_t>(y, x) = on(rng) ? 255 : 0;
  cv::Mat fg = cv::Mat::zeros(20, 24, CV_64FC1);
  fg.setTo(1.0, pred);
  EXPECT_NEAR(*weighted_fmeasure(pred, gt), reference_wfb(fg, gt), 1e-12);
}

TEST(WeightedFMeasure, GtTouchingTheImageEdge) {
  // Zero padding lowers EA next to the edge, so even an empty prediction scores above 0 here.
  std::mt19937 rng(19);
  const cv::Mat corner = rectangle_mask(15, 18, {0, 0, 5, 4});
  const cv::Mat full_side = rectangle_mask(15, 18, {13, 0, 5, 15});
  for (const cv::Mat& gt : {corner, full_side}) {
    const cv::Mat fg = random_unit_map(15, 18, rng);
    EXPECT_NEAR(*weighted_fmeasure(fg, gt), reference_wfb(fg, gt), 1e-12);
    const cv::Mat empty = cv::Mat::zeros(15, 18, CV_64FC1);
    const double empty_score = *weighted_fmeasure(empty, gt);
    EXPECT_GT(empty_score, 0.0);
    EXPECT_NEAR(empty_score, reference_wfb(empty, gt), 1e-12);
  }
  const cv::Mat everything = cv::Mat::ones(6, 7, CV_8UC1);
  EXPECT_NEAR(*weighted_fmeasure(everything, everything), 1.0, 1e-12);
}

TEST(WeightedFMeasure, OnePixelForeground) {
  std::mt19937 rng(23);
  for (const cv::Point p : {cv::Point(6, 5), cv::Point(0, 0), cv::Point(12, 9)}) {
    cv::Mat gt = cv::Mat::zeros(10, 13, CV_8UC1);
    gt.at<uint8_t>(p) = 1;
    const cv::Mat fg = random_unit_map(10, 13, rng);
    EXPECT_NEAR(*weighted_fmeasure(fg, gt), reference_wfb(fg, gt), 1e-12);
    EXPECT_NEAR(*weighted_fmeasure(gt, gt), 1.0, 1e-12);
  }
}

TEST(WeightedFMeasure, FloatDoubleAndMaskInputsAgree) {
  const cv::Mat gt = rectangle_mask(30, 30, {8, 8, 12, 10});
  cv::Mat pred = rectangle_mask(30, 30, {10, 7, 12, 12});
  cv::Mat as_float, as_double;
  pred.convertTo(as_float, CV_32FC1);
  pred.convertTo(as_double, CV_64FC1);
  const double from_mask = *weighted_fmeasure(pred, gt);
  EXPECT_EQ(from_mask, *weighted_fmeasure(as_float, gt));
  EXPECT_EQ(from_mask, *weighted_fmeasure(as_double, gt));
  EXPECT_NEAR(from_mask, reference_wfb(as_double, gt), 1e-12);
}

TEST(WeightedFMeasure, ViewsIntoLargerImagesAndReusedScratchGiveTheSameScore) {
  // Scores of sub-image views (row stride != width) equal those of compact copies, in any order of sizes, so the
  // per-thread scratch buffers carry nothing from one call to the next.
  std::mt19937 rng(31);
  const cv::Mat big_fg = random_unit_map(60, 80, rng);
  cv::Mat big_gt = cv::Mat::zeros(60, 80, CV_8UC1);
  big_gt(cv::Rect(20, 15, 30, 20)).setTo(1);
  const cv::Rect views[] = {{10, 5, 50, 40}, {0, 0, 80, 60}, {25, 18, 8, 6}, {15, 10, 45, 35}};
  std::vector<double> from_views;
  for (const auto& r : views) from_views.push_back(*weighted_fmeasure(big_fg(r), big_gt(r)));
  for (size_t i = 0; i < std::size(views); ++i) {
    const cv::Mat fg = big_fg(views[i]).clone(), gt = big_gt(views[i]).clone();
    EXPECT_EQ(from_views[i], *weighted_fmeasure(fg, gt)) << "view " << i;
    EXPECT_NEAR(from_views[i], reference_wfb(fg, gt), 1e-12) << "view " << i;
  }
  const NearestForeground view = nearest_foreground(big_gt(views[0]));
  const NearestForeground copy = nearest_foreground(big_gt(views[0]).clone());
  EXPECT_EQ(cv::countNonZero(view.squared_distance != copy.squared_distance), 0);
}

// ---- the rules for bad input ----

TEST(WeightedFMeasure, EmptyGroundTruthHasNoScore) {
  std::mt19937 rng(29);
  EXPECT_FALSE(weighted_fmeasure(random_unit_map(8, 9, rng), cv::Mat::zeros(8, 9, CV_8UC1)).has_value());
  EXPECT_FALSE(weighted_fmeasure(cv::Mat::zeros(8, 9, CV_8UC1), cv::Mat::zeros(8, 9, CV_8UC1)).has_value());
}

TEST(WeightedFMeasure, RejectsValuesOutsideTheUnitIntervalAndNaN) {
  const cv::Mat gt = rectangle_mask(8, 8, {2, 2, 3, 3});
  cv::Mat fg = cv::Mat::zeros(8, 8, CV_32FC1);
  fg.at<float>(1, 1) = 1.5f;
  EXPECT_THROW(weighted_fmeasure(fg, gt), std::invalid_argument);
  fg.at<float>(1, 1) = -0.1f;
  EXPECT_THROW(weighted_fmeasure(fg, gt), std::invalid_argument);
  fg.at<float>(1, 1) = std::numeric_limits<float>::quiet_NaN();
  try {
    weighted_fmeasure(fg, gt);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("row 1, column 1"), std::string::npos) << e.what();
  }
}

TEST(WeightedFMeasure, RejectsMismatchedSizesAndTypes) {
  const cv::Mat gt = rectangle_mask(8, 8, {2, 2, 3, 3});
  EXPECT_THROW(weighted_fmeasure(cv::Mat::zeros(8, 9, CV_32FC1), gt), std::invalid_argument);
  EXPECT_THROW(weighted_fmeasure(cv::Mat::zeros(8, 8, CV_16UC1), gt), std::invalid_argument);
  cv::Mat gt_float;
  gt.convertTo(gt_float, CV_32FC1);
  EXPECT_THROW(weighted_fmeasure(gt_float, gt_float), std::invalid_argument);
}

}  // namespace
}  // namespace affctx::eval
