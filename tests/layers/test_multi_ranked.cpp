// Multi's ranked maps: its rank branches combined per affordance, min(1, p1 + p2/2 + p3/4), pasted like the
// probability maps; the other variants have none.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "layers/affcontext.h"
#include "tests/small_affcontext.h"

namespace affctx {
namespace {

constexpr int kHeight = 48, kWidth = 64;

TEST(MultiRanked, CombinesTheRankBranchesWithHalvingWeights) {
  // Two detections, 2x2 masks; branch r puts probability q_r on affordance 3 (channel 3) everywhere.
  std::vector<Tensor> probs;
  const float q[3] = {0.4f, 0.5f, 0.8f};
  for (float v : q) {
    Tensor p({2, 8, 2, 2});
    for (int64_t d = 0; d < 2; ++d)
      for (int64_t i = 0; i < 4; ++i) {
        p[(d * 8 + 3) * 4 + i] = v;
        p[(d * 8 + 0) * 4 + i] = 1 - v;
      }
    probs.push_back(p);
  }
  const Tensor out = combine_rank_probabilities(probs);
  ASSERT_EQ(out.shape(), (std::vector<int64_t>{2, 7, 2, 2}));
  for (int64_t d = 0; d < 2; ++d)
    for (int64_t i = 0; i < 4; ++i) {
      EXPECT_FLOAT_EQ(out[(d * 7 + 2) * 4 + i], 0.4f + 0.25f + 0.2f);  // affordance id 3 is output channel 2
      EXPECT_FLOAT_EQ(out[(d * 7 + 0) * 4 + i], 0.f);
    }
  // Clipped at 1.
  for (auto& p : probs)
    for (int64_t i = 0; i < 4; ++i) p[(0 * 8 + 3) * 4 + i] = 1.f;
  EXPECT_FLOAT_EQ(combine_rank_probabilities(probs)[(0 * 7 + 2) * 4], 1.f);
  // One branch: its probabilities.
  EXPECT_FLOAT_EQ(combine_rank_probabilities({probs[1]})[(1 * 7 + 2) * 4], 0.5f);
  EXPECT_THROW(combine_rank_probabilities({}), std::invalid_argument);
  EXPECT_THROW(combine_rank_probabilities({probs[0], Tensor({2, 8, 3, 3})}), std::invalid_argument);
}

TEST(MultiRanked, InferenceGivesRankedMapsForMultiOnly) {
  Tensor image({1, 3, kHeight, kWidth});
  Rng rng(3);
  for (int64_t i = 0; i < image.numel(); ++i) image[i] = static_cast<float>(rng.uniform(-60, 60));
  AffContextConfig c = testing::small_affcontext_config();
  Rng init(7);
  const AffordanceMaps plain = AffContext(c, init).infer(image, 1.0f, kHeight, kWidth);
  EXPECT_TRUE(plain.ranked.empty());
  c.multi = true;
  c.multi_ranks = 3;
  Rng init_multi(7);
  const AffordanceMaps multi = AffContext(c, init_multi).infer(image, 1.0f, kHeight, kWidth);
  ASSERT_FALSE(multi.detections.empty());
  ASSERT_EQ(multi.ranked.size(), static_cast<size_t>(kNumAffordances));
  double above = 0;
  for (int a = 0; a < kNumAffordances; ++a) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(multi.ranked[a], &lo, &hi);
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 1.0);
    // At least the rank-1 branch's probability (its weight is 1, the others add), wherever a box reaches.
    cv::Mat gap = multi.ranked[a] - multi.probability[a];
    double min_gap = 0, max_gap = 0;
    cv::minMaxLoc(gap, &min_gap, &max_gap);
    EXPECT_GE(min_gap, -1e-6);
    above = std::max(above, max_gap);
  }
  EXPECT_GT(above, 1e-3) << "the lower-rank branches add to the rank-1 branch's maps";
}

}  // namespace
}  // namespace affctx
