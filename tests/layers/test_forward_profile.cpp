// AffContext's optional ForwardProfile: every part's FLOPs equal the count worked out by hand from the layer
// sizes and the RoI counts the profile reports, and profiling changes neither the losses nor the outputs.
#include <gtest/gtest.h>

#include "autograd/flops.h"
#include "layers/affcontext.h"

namespace affctx {
namespace {

constexpr int kHeight = 48, kWidth = 64;

AffContextConfig small_config() {
  AffContextConfig c;
  c.backbone_width = 0.125;  // 8, 16, 32, 64, 64
  c.input_std = 60;
  c.rpn_channels = 16;
  c.anchor_scales = {2, 4};
  c.rpn_pre_nms_train = 200, c.rpn_post_nms_train = 50;
  c.rpn_pre_nms_test = 100, c.rpn_post_nms_test = 20;
  c.fc_dim = 32;
  c.mask_channels = 16;
  c.mask_fine_channels = 8;
  c.deconv1 = {4, 2, 1}, c.deconv2 = {4, 2, 1}, c.deconv3 = {4, 2, 1};  // 7 -> 14 -> 28 -> 56
  c.score_threshold = 0.0;  // every detection up to max_detections reaches the mask branch
  return c;
}

struct Scene {
  Tensor image{{1, 3, kHeight, kWidth}};
  GroundTruth gt;
};

Scene make_scene() {
  Scene s;
  Rng rng(3);
  for (int64_t i = 0; i < s.image.numel(); ++i) s.image[i] = static_cast<float>(rng.uniform(-60, 60));
  s.gt.box = {16, 10, 47, 37};
  s.gt.label = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  s.gt.label(cv::Rect(16, 10, 32, 28)).setTo(2);
  s.gt.attributes[1] = 1;
  for (int a = 0; a < kNumAffordances; ++a) s.gt.ranks.push_back(cv::Mat::zeros(kHeight, kWidth, CV_8UC1));
  return s;
}

double conv_flops(double n, double c_in, double c_out, double pixels, double k) {
  return 2 * n * c_out * pixels * c_in * k * k;
}

// VGG-16 at width 1/8 on 64x48: stages at 64x48, 32x24, 16x12, 8x6, 4x3.
double backbone_flops() {
  const int width[5] = {8, 16, 32, 64, 64}, depth[5] = {2, 2, 3, 3, 3};
  double flops = 0, c_in = 3;
  int h = kHeight, w = kWidth;
  for (int s = 0; s < 5; ++s) {
    for (int k = 0; k < depth[s]; ++k, c_in = width[s]) flops += conv_flops(1, c_in, width[s], h * w, 3);
    h = (h + 1) / 2, w = (w + 1) / 2;
  }
  return flops;
}

double detection_flops(const AffContextConfig& c, double rois) {
  const double flat = 64 * 49, fc = c.fc_dim;
  return 2 * rois * (flat * fc + fc * fc + fc * 2 + fc * 8 + (c.attribute ? fc * 7 : 0));
}

double mask_flops(const AffContextConfig& c, double rois) {
  const double ch = c.mask_channels, f = c.mask_fine_channels, in = 64, a = 14 * 14, b = 28 * 28, m = 56 * 56;
  double flops = conv_flops(rois, in, ch, 49, 1) + conv_flops(rois, ch, ch, 49, 3) +
                 2 * rois * ch * 49 * ch * 16 +                      // deconv1, per input pixel
                 2 * conv_flops(rois, ch, ch, a, 3) + 2 * rois * ch * a * f * 16 +  // conv_b1, conv_b2, deconv2
                 2 * conv_flops(rois, f, f, b, 3) + 2 * rois * f * b * f * 16 +     // conv_c1, conv_c2, deconv3
                 conv_flops(rois, f, 8, m, 1);
  if (c.attention)  // query, key (C/8), value; energy Q^T K and the attended sum
    flops += 2 * conv_flops(rois, ch, ch / 8, a, 1) + conv_flops(rois, ch, ch, a, 1) + 2 * rois * a * a * (ch / 8) +
             2 * rois * ch * a * a;
  return flops;
}

TEST(ForwardProfile, TrainingPartsCountTheirLayersFlops) {
  const AffContextConfig c = small_config();
  Rng init(1);
  AffContext model(c, init);
  const Scene s = make_scene();
  Rng rng(5);
  ForwardProfile p;
  FlopScope whole;
  const LossTerms losses = model.forward_train(s.image, 1.0f, s.gt, rng, &p);
  ASSERT_EQ(p.detection_rois, c.rois_per_image);
  ASSERT_GT(p.mask_rois, 0);
  EXPECT_DOUBLE_EQ(p.backbone.flops, backbone_flops());
  const double anchors = 6.0;  // 2 scales x 3 ratios, on the 4x3 feature map
  EXPECT_DOUBLE_EQ(p.rpn.flops, conv_flops(1, 64, 16, 12, 3) + conv_flops(1, 16, 6 * anchors, 12, 1));
  EXPECT_DOUBLE_EQ(p.detection.flops, detection_flops(c, p.detection_rois));
  EXPECT_DOUBLE_EQ(p.mask.flops, mask_flops(c, p.mask_rois));
  EXPECT_EQ(p.targets.flops, 0.0);
  EXPECT_EQ(p.losses.flops, 0.0);
  // The part scopes nest inside the caller's: the whole forward is the sum of the parts.
  EXPECT_DOUBLE_EQ(whole.total(), p.backbone.flops + p.rpn.flops + p.detection.flops + p.mask.flops);
  for (const PartCost* part : {&p.backbone, &p.rpn, &p.detection, &p.mask, &p.targets, &p.losses})
    EXPECT_GT(part->seconds, 0.0);

  // Profiling is observation only: the same seeds give the same losses without it.
  Rng rng2(5);
  const LossTerms plain = model.forward_train(s.image, 1.0f, s.gt, rng2);
  EXPECT_FLOAT_EQ(plain.total.item(), losses.total.item());
}

TEST(ForwardProfile, InferenceCountsProposalsAndDetections) {
  AffContextConfig c = small_config();
  Rng init(1);
  AffContext model(c, init);
  model.train(false);
  const Scene s = make_scene();
  ForwardProfile p;
  const AffordanceMaps maps = model.infer(s.image, 1.0f, kHeight, kWidth, &p);
  ASSERT_GT(p.detection_rois, 0);
  EXPECT_LE(p.detection_rois, c.rpn_post_nms_test);
  EXPECT_EQ(p.mask_rois, static_cast<int>(maps.detections.size()));
  EXPECT_DOUBLE_EQ(p.backbone.flops, backbone_flops());
  EXPECT_DOUBLE_EQ(p.detection.flops, detection_flops(c, p.detection_rois));
  EXPECT_DOUBLE_EQ(p.mask.flops, mask_flops(c, p.mask_rois));
  EXPECT_GT(p.targets.seconds, 0.0);  // proposals, NMS and pasting

  const AffordanceMaps plain = model.infer(s.image, 1.0f, kHeight, kWidth);
  EXPECT_EQ(cv::countNonZero(plain.label != maps.label), 0);
}

}  // namespace
}  // namespace affctx
