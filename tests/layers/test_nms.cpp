// Greedy NMS and top-N.
#include <gtest/gtest.h>

#include <cmath>

#include "core/random.h"
#include "layers/nms.h"

namespace affctx {
namespace {

TEST(Nms, SuppressesOverlapsAboveThresholdInScoreOrder) {
  const std::vector<Box> boxes{
      {0, 0, 9, 9},      // 0
      {1, 0, 10, 9},     // 1: IoU 90/110 = 0.82 with 0
      {50, 50, 59, 59},  // 2: alone
      {5, 0, 14, 9},     // 3: IoU 50/150 = 0.33 with 0, 60/140 = 0.43 with 1
  };
  const std::vector<float> scores{0.8f, 0.9f, 0.1f, 0.7f};
  // Box 1 wins, suppresses 0 (0.82 > 0.5); 3 (0.43) survives; then 2.
  EXPECT_EQ(nms(boxes, scores, 0.5f), (std::vector<int>{1, 3, 2}));
  // At 0.4, box 3 goes as well.
  EXPECT_EQ(nms(boxes, scores, 0.4f), (std::vector<int>{1, 2}));
  // IoU exactly at the threshold is kept (strictly greater suppresses).
  const std::vector<Box> pair{{0, 0, 9, 9}, {0, 0, 9, 4}};  // IoU 0.5
  EXPECT_EQ(nms(pair, {1.0f, 0.5f}, 0.5f), (std::vector<int>{0, 1}));
  EXPECT_EQ(nms(boxes, scores, 0.5f, 2), (std::vector<int>{1, 3}));
  EXPECT_TRUE(nms(boxes, scores, 0.5f, 0).empty());
}

TEST(Nms, TopNOrdersByScoreAndPutsNaNLast) {
  const std::vector<float> scores{0.2f, NAN, 0.9f, 0.2f, 0.5f};
  EXPECT_EQ(top_n_by_score(scores, 3), (std::vector<int>{2, 4, 0}));
  EXPECT_EQ(top_n_by_score(scores, -1), (std::vector<int>{2, 4, 0, 3, 1}));
  EXPECT_EQ(top_n_by_score(scores, 10).size(), 5u);
}

// The textbook algorithm, written with box_iou, for comparison with the vectorised one.
std::vector<int> reference_nms(const std::vector<Box>& boxes, const std::vector<float>& scores, float threshold) {
  std::vector<int> keep;
  for (int i : top_n_by_score(scores, -1)) {
    bool overlaps = false;
    for (int k : keep) overlaps |= box_iou(boxes[i], boxes[k]) > threshold;
    if (!overlaps) keep.push_back(i);
  }
  return keep;
}

TEST(Nms, MatchesReferenceOnRandomBoxes) {
  Rng rng(9);
  std::vector<Box> boxes;
  std::vector<float> scores;
  for (int i = 0; i < 400; ++i) {
    const float x = static_cast<float>(rng.uniform(0, 200)), y = static_cast<float>(rng.uniform(0, 200));
    const float w = static_cast<float>(rng.uniform(-2, 60)), h = static_cast<float>(rng.uniform(1, 60));
    boxes.push_back({x, y, x + w, y + h});  // a few degenerate (w < -1)
    scores.push_back(static_cast<float>(rng.uniform()));
  }
  for (float t : {0.3f, 0.5f, 0.7f}) EXPECT_EQ(nms(boxes, scores, t), reference_nms(boxes, scores, t)) << t;
}

TEST(Nms, RejectsMismatchedScores) {
  EXPECT_THROW(nms({{0, 0, 1, 1}}, {}, 0.5f), std::invalid_argument);
}

}  // namespace
}  // namespace affctx
