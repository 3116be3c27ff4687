// Proposal layer: decode, clip, min size, top-N, NMS.
#include <gtest/gtest.h>

#include "core/random.h"
#include "layers/anchors.h"
#include "layers/proposals.h"

namespace affctx {
namespace {

TEST(Proposals, DecodesClipsFiltersAndSuppresses) {
  const std::vector<Box> anchors{
      {0, 0, 31, 31},      // 0: score 0.9
      {2, 0, 33, 31},      // 1: overlaps 0 heavily (IoU 0.88), score 0.8 -> suppressed
      {60, 60, 69, 69},    // 2: 10 px wide < min size 16 -> dropped
      {-20, -20, 40, 40},  // 3: clipped to [0,0,40,40], IoU with 0 = 1024/1681 = 0.61, kept
      {50, 0, 81, 31},     // 4: shifted right by delta dx = 1 -> [82,0,113,31], clipped to x2 99
  };
  Tensor probs = Tensor::from_data({5}, std::vector<float>{0.9f, 0.8f, 0.95f, 0.5f, 0.7f}.data(), 5);
  Tensor deltas({5, 4});
  deltas[4 * 4 + 0] = 1.0f;
  ProposalOptions opt = ProposalOptions::testing();
  const Proposals p = generate_proposals(probs, deltas, anchors, 100, 100, 1.0f, opt);
  ASSERT_EQ(p.boxes.size(), 3u);
  EXPECT_FLOAT_EQ(p.scores[0], 0.9f);
  EXPECT_FLOAT_EQ(p.scores[1], 0.7f);
  EXPECT_FLOAT_EQ(p.scores[2], 0.5f);
  EXPECT_NEAR(p.boxes[1][0], 82.0f, 1e-4);
  EXPECT_FLOAT_EQ(p.boxes[1][2], 99.0f);
  EXPECT_FLOAT_EQ(p.boxes[2][0], 0.0f);
  EXPECT_FLOAT_EQ(p.boxes[2][3], 40.0f);
  // image_scale 0.5 halves the min size: anchor 2 (10 px) still too small; min 8 px lets it in.
  EXPECT_EQ(generate_proposals(probs, deltas, anchors, 100, 100, 0.5f, opt).boxes.size(), 4u);
  // pre_nms_top_n 2 keeps boxes 0 and 1 only, and NMS removes 1.
  opt.pre_nms_top_n = 2;
  EXPECT_EQ(generate_proposals(probs, deltas, anchors, 100, 100, 1.0f, opt).boxes.size(), 1u);
  opt = ProposalOptions::testing();
  opt.post_nms_top_n = 2;
  EXPECT_EQ(generate_proposals(probs, deltas, anchors, 100, 100, 1.0f, opt).boxes.size(), 2u);
}

TEST(Proposals, RespectsTopNOnAFullFeatureMap) {
  const std::vector<Box> anchors = shift_anchors(generate_anchors(), 16, 16, 16);
  const int64_t n = static_cast<int64_t>(anchors.size());
  Tensor probs({n});
  Rng rng(5);
  for (int64_t i = 0; i < n; ++i) probs[i] = static_cast<float>(rng.uniform());
  Tensor deltas({n, 4});
  ProposalOptions opt{600, 50, 0.7f, 16.0f};
  const Proposals p = generate_proposals(probs, deltas, anchors, 256, 256, 1.0f, opt);
  EXPECT_EQ(p.boxes.size(), 50u);
  for (size_t i = 1; i < p.scores.size(); ++i) EXPECT_GE(p.scores[i - 1], p.scores[i]);
  for (const Box& b : p.boxes) {
    EXPECT_GE(b[0], 0);
    EXPECT_LE(b[2], 255);
    EXPECT_GE(box_width(b), 16);
  }
}

TEST(Proposals, RejectsMismatchedSizes) {
  EXPECT_THROW(generate_proposals(Tensor({3}), Tensor({2, 4}), {{0, 0, 1, 1}, {0, 0, 1, 1}}, 10, 10, 1.0f,
                                  ProposalOptions()),
               std::invalid_argument);
}

}  // namespace
}  // namespace affctx
