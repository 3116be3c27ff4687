// Box geometry: IoU, encode/decode, clipping, normalisation.
#include <gtest/gtest.h>

#include "layers/boxes.h"

namespace affctx {
namespace {

TEST(Boxes, WidthUsesPlusOneConvention) {
  const Box b{10, 20, 19, 39};
  EXPECT_FLOAT_EQ(box_width(b), 10);
  EXPECT_FLOAT_EQ(box_height(b), 20);
  EXPECT_FLOAT_EQ(box_area(b), 200);
}

TEST(Boxes, IoUMatrixMatchesHandComputedValues) {
  const std::vector<Box> a{{0, 0, 9, 9}, {100, 100, 109, 109}};
  const std::vector<Box> b{{0, 0, 9, 9}, {5, 0, 14, 9}, {0, 0, 4, 4}, {10, 10, 19, 19}};
  const Eigen::MatrixXf iou = box_iou(a, b);
  ASSERT_EQ(iou.rows(), 2);
  ASSERT_EQ(iou.cols(), 4);
  EXPECT_FLOAT_EQ(iou(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(iou(0, 1), 50.0f / 150.0f);  // 5x10 overlap of two 10x10 boxes
  EXPECT_FLOAT_EQ(iou(0, 2), 25.0f / 100.0f);  // contained 5x5
  EXPECT_FLOAT_EQ(iou(0, 3), 0.0f);            // touching corners do not overlap (x 10 > 9)
  for (int j = 0; j < 4; ++j) EXPECT_FLOAT_EQ(iou(1, j), 0.0f);
  // Symmetric.
  EXPECT_FLOAT_EQ(box_iou(b[1], a[0]), iou(0, 1));
}

TEST(Boxes, IoUOfDegenerateBoxIsZero) {
  EXPECT_FLOAT_EQ(box_iou(Box{5, 5, 3, 3}, Box{0, 0, 9, 9}), 0.0f);
  EXPECT_EQ(box_iou(std::vector<Box>{}, std::vector<Box>{{0, 0, 1, 1}}).rows(), 0);
}

TEST(Boxes, EncodeMatchesBboxTransform) {
  // Reference 10x10 centred at 5, target 20x10 centred at 15 -> dx 1, dy 0, dw log 2, dh 0.
  const BoxDelta d = encode_box({0, 0, 9, 9}, {5, 0, 24, 9});
  EXPECT_FLOAT_EQ(d[0], 1.0f);
  EXPECT_FLOAT_EQ(d[1], 0.0f);
  EXPECT_NEAR(d[2], std::log(2.0f), 1e-6);
  EXPECT_NEAR(d[3], 0.0f, 1e-6);
}

TEST(Boxes, EncodeDecodeRoundTrip) {
  const std::vector<Box> refs{{0, 0, 15, 15}, {-56, -56, 71, 71}, {10.5f, 3, 40, 90}, {100, 50, 130, 60}};
  const std::vector<Box> targets{{3, 4, 30, 20}, {0, 0, 99, 49}, {12, 1, 35, 120}, {90, 40, 160, 95}};
  const std::vector<Box> decoded = decode_boxes(refs, encode_boxes(refs, targets));
  for (size_t i = 0; i < refs.size(); ++i)
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(decoded[i][k], targets[i][k], 1e-3) << "box " << i << " coord " << k;
  // Zero delta is the identity.
  const Box same = decode_box(refs[2], {0, 0, 0, 0});
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(same[k], refs[2][k], 1e-4);
}

TEST(Boxes, DecodeClampsHugeLogScale) {
  const Box b = decode_box({0, 0, 15, 15}, {0, 0, 100, 100});
  EXPECT_TRUE(std::isfinite(b[2]));
  EXPECT_NEAR(box_width(b), 1000.0f, 1e-2);  // 16 * 1000/16
}

TEST(Boxes, NormalizationRoundTrip) {
  const BoxNormalization norm;
  const BoxDelta d{0.1f, -0.2f, 0.4f, 0.2f};
  const BoxDelta n = norm.normalize(d);
  EXPECT_FLOAT_EQ(n[0], 1.0f);
  EXPECT_FLOAT_EQ(n[1], -2.0f);
  EXPECT_FLOAT_EQ(n[2], 2.0f);
  EXPECT_FLOAT_EQ(n[3], 1.0f);
  const BoxDelta back = norm.denormalize(n);
  for (int k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(back[k], d[k]);
}

TEST(Boxes, ClipToImage) {
  const Box c = clip_box({-5, 3, 700, 500}, 480, 640);
  EXPECT_FLOAT_EQ(c[0], 0);
  EXPECT_FLOAT_EQ(c[1], 3);
  EXPECT_FLOAT_EQ(c[2], 639);
  EXPECT_FLOAT_EQ(c[3], 479);
}

TEST(Boxes, EncodeRejectsEmptyBoxAndMismatchedLists) {
  EXPECT_THROW(encode_box({0, 0, -2, 5}, {0, 0, 5, 5}), std::invalid_argument);
  EXPECT_THROW(encode_boxes({{0, 0, 5, 5}}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace affctx
