// Anchors against py-faster-rcnn's generate_anchors values, and the shifted layout.
#include <gtest/gtest.h>

#include "layers/anchors.h"

namespace affctx {
namespace {

void expect_box(const Box& got, const Box& want, const std::string& what) {
  for (int k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(got[k], want[k]) << what << " coord " << k;
}

TEST(Anchors, MatchPyFasterRcnnValues) {
  const std::vector<Box> a = generate_anchors();  // base 16, ratios 0.5 1 2, scales 2 4 8 16 32
  ASSERT_EQ(a.size(), 15u);
  // Ratio 1 (index 1), scale 8 (index 2): the hand-computed [-56,-56,71,71].
  expect_box(a[1 * 5 + 2], {-56, -56, 71, 71}, "ratio 1 scale 8");
  // The well-known 9 anchors of scales 8,16,32 (generate_anchors() in py-faster-rcnn).
  expect_box(a[0 * 5 + 2], {-84, -40, 99, 55}, "ratio 0.5 scale 8");
  expect_box(a[0 * 5 + 3], {-176, -88, 191, 103}, "ratio 0.5 scale 16");
  expect_box(a[0 * 5 + 4], {-360, -184, 375, 199}, "ratio 0.5 scale 32");
  expect_box(a[1 * 5 + 3], {-120, -120, 135, 135}, "ratio 1 scale 16");
  expect_box(a[1 * 5 + 4], {-248, -248, 263, 263}, "ratio 1 scale 32");
  expect_box(a[2 * 5 + 2], {-36, -80, 51, 95}, "ratio 2 scale 8");
  expect_box(a[2 * 5 + 3], {-80, -168, 95, 183}, "ratio 2 scale 16");
  expect_box(a[2 * 5 + 4], {-168, -344, 183, 359}, "ratio 2 scale 32");
  // Ratio 0.5: ws = round(sqrt(512)) = 23, hs = round(11.5) = 12 (half to even); scale 2 -> 46 x 24 around 7.5.
  expect_box(a[0 * 5 + 0], {-15, -4, 30, 19}, "ratio 0.5 scale 2");
  expect_box(a[1 * 5 + 0], {-8, -8, 23, 23}, "ratio 1 scale 2");
  expect_box(a[2 * 5 + 1], {-14, -36, 29, 51}, "ratio 2 scale 4");  // 11x22 * 4 = 44 x 88
}

TEST(Anchors, ShiftLayoutIsPositionMajorAnchorMinor) {
  AnchorOptions opt;
  opt.ratios = {1.0f};
  opt.scales = {1.0f, 2.0f};
  const std::vector<Box> base = generate_anchors(opt);
  const int h = 3, w = 4, a = 2;
  const std::vector<Box> all = shift_anchors(base, h, w, 16);
  ASSERT_EQ(all.size(), static_cast<size_t>(h * w * a));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < a; ++k) {
        const Box& b = all[(y * w + x) * a + k];
        expect_box(b, {base[k][0] + 16 * x, base[k][1] + 16 * y, base[k][2] + 16 * x, base[k][3] + 16 * y},
                   "y " + std::to_string(y) + " x " + std::to_string(x) + " a " + std::to_string(k));
      }
}

TEST(Anchors, RejectBadOptions) {
  AnchorOptions opt;
  opt.ratios = {};
  EXPECT_THROW(generate_anchors(opt), std::invalid_argument);
  opt.ratios = {-1.0f};
  EXPECT_THROW(generate_anchors(opt), std::invalid_argument);
}

}  // namespace
}  // namespace affctx
