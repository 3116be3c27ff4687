// Greedy NMS and top-N.
#include <gtest/gtest.h>

#include <cmath>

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

TEST(Nms, RejectsMismatchedScores) {
  EXPECT_THROW(nms({{0, 0, 1, 1}}, {}, 0.5f), std::invalid_argument);
}

}  // namespace
}  // namespace affctx
