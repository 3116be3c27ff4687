// The class-aware detector (model.detector: classes, the AffNet baseline): the detection branch's widths, the RoI
// targets labelled with the gt object's category, a training step whose classification loss is the softmax CE over
// the 18 classes, and inference that labels each detection with its arg-max category.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "layers/affcontext.h"
#include "layers/detection_head.h"
#include "layers/proposal_targets.h"
#include "tests/small_affcontext.h"

namespace affctx {
namespace {

constexpr int kHeight = 48, kWidth = 64;

AffContextConfig class_config() {
  AffContextConfig c = testing::small_affcontext_config();
  c.detector = "classes";
  c.rpn_pre_nms_train = 200, c.rpn_post_nms_train = 50;
  return c;
}

TEST(ClassDetector, HeadWidthsFollowTheDetectorAndTheBoxLayout) {
  Rng rng(1);
  const Variable features(Tensor({5, 8, 7, 7}));
  for (const auto& [detector, specific, classes, deltas] :
       {std::tuple{"objectness", true, 2, 8}, std::tuple{"objectness", false, 2, 4},
        std::tuple{"classes", true, 18, 72}, std::tuple{"classes", false, 18, 4}}) {
    SCOPED_TRACE(std::string(detector) + (specific ? " class-specific" : " agnostic"));
    AffContextConfig c = class_config();
    c.detector = detector;
    c.class_specific_bbox = specific;
    EXPECT_EQ(c.detection_classes(), classes);
    const DetectionHead head(8, c, rng);
    const DetectionOutput out = head.forward(features, rng);
    EXPECT_EQ(out.classification.shape(), (Shape{5, classes}));
    EXPECT_EQ(out.deltas.shape(), (Shape{5, deltas}));
  }
}

TEST(ClassDetector, AnUnknownDetectorIsAnErrorNamingTheKey) {
  AffContextConfig c;
  c.detector = "foo";
  try {
    c.validate();
    FAIL() << "validate accepted model.detector: foo";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("model.detector"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("foo"), std::string::npos) << e.what();
  }
}

TEST(ClassDetector, VariantNamesSayTheDetector) {
  AffContextConfig c;
  c.attention = c.attribute = false;
  EXPECT_EQ(c.variant_name(), "Obj-wise");
  c.detector = "classes";
  EXPECT_EQ(c.variant_name(), "AffNet");
  c.attention = true;
  EXPECT_EQ(c.variant_name(), "AffNet+attention");
  c.attribute = true;
  EXPECT_EQ(c.variant_name(), "AffContext+classes");
}

TEST(ClassDetector, RoiTargetsCarryTheCategoryAndItsBoxColumns) {
  const std::vector<Box> gt{{0, 0, 99, 99}, {200, 200, 259, 259}};
  const std::vector<Box> proposals{{5, 0, 104, 99}, {200, 205, 259, 264}, {400, 400, 450, 450}};
  ProposalTargetOptions opt;
  opt.rois_per_image = 8;
  opt.fg_fraction = 0.5f;
  Rng rng(2);
  ProposalTargets t = sample_rois(proposals, gt, opt, rng);
  const ProposalTargets agnostic = t;
  const int classes = 18;
  assign_roi_classes(t, {4, 16}, classes);  // category 4 -> class 5, category 16 -> class 17
  ASSERT_EQ(t.bbox_targets.shape(), (Shape{8, classes * 4}));
  ASSERT_EQ(t.bbox_inside_weights.shape(), (Shape{8, classes * 4}));
  ASSERT_GT(t.num_fg, 0);
  for (int i = 0; i < static_cast<int>(t.rois.size()); ++i) {
    const int g = t.gt_index[i];
    const int label = i < t.num_fg ? (g == 0 ? 5 : 17) : 0;
    EXPECT_EQ(t.labels[i], label) << i;
    for (int col = 0; col < classes * 4; ++col) {
      const bool in_slot = i < t.num_fg && col / 4 == label;
      EXPECT_FLOAT_EQ(t.bbox_inside_weights[i * classes * 4 + col], in_slot ? 1.f : 0.f) << i << " " << col;
      EXPECT_FLOAT_EQ(t.bbox_outside_weights[i * classes * 4 + col], in_slot ? 1.f : 0.f) << i << " " << col;
      EXPECT_FLOAT_EQ(t.bbox_targets[i * classes * 4 + col],
                      in_slot ? agnostic.bbox_targets_agnostic[i * 4 + col % 4] : 0.f) << i << " " << col;
    }
  }
  EXPECT_THROW(assign_roi_classes(t, {4}, classes), std::invalid_argument);       // one class per gt box
  EXPECT_THROW(assign_roi_classes(t, {4, 17}, classes), std::invalid_argument);   // 17 + 1 is past the last
}

struct Scene {
  Tensor image{{1, 3, kHeight, kWidth}};
  GroundTruth gt;
};

Scene make_scene(int category) {
  Scene s;
  Rng rng(3);
  for (int64_t i = 0; i < s.image.numel(); ++i) s.image[i] = static_cast<float>(rng.uniform(-60, 60));
  s.gt.box = {16, 10, 47, 37};
  s.gt.category = category;
  s.gt.label = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  s.gt.label(cv::Rect(16, 10, 32, 28)).setTo(2);
  s.gt.attributes[1] = 1;
  for (int a = 0; a < kNumAffordances; ++a) s.gt.ranks.push_back(cv::Mat::zeros(kHeight, kWidth, CV_8UC1));
  return s;
}

TEST(ClassDetector, TrainsTheClassHeadFromTheObjectsCategory) {
  Rng init(1);
  AffContext model(class_config(), init);
  model.train(true);
  const Scene s = make_scene(9);
  Rng rng(5);
  const LossTerms losses = model.forward_train(s.image, 1.0f, s.gt, rng);
  double cls = std::nan("");
  for (const auto& [name, term] : losses.terms)
    if (name == "cls") cls = term.item();
  // Nearly uniform logits at initialisation (N(0, 0.01) weights): CE ~ log 18, times w_cls.
  EXPECT_NEAR(cls, model.config().w_cls * std::log(18.0), 0.5) << "the class loss is CE over 18 classes";
  losses.total.backward();
  bool class_grad = false;
  for (const auto& [name, parameter] : model.named_parameters())
    if (name == "detection.cls.weight") {
      ASSERT_EQ(parameter.grad().numel(), 18 * model.config().fc_dim);
      for (int64_t i = 0; i < parameter.grad().numel(); ++i) class_grad |= parameter.grad()[i] != 0.f;
    }
  EXPECT_TRUE(class_grad);

  Scene unknown = make_scene(-1);
  Rng rng2(5);
  EXPECT_THROW(model.forward_train(unknown.image, 1.0f, unknown.gt, rng2), std::invalid_argument);
}

TEST(ClassDetector, InferenceLabelsEachDetectionWithItsCategory) {
  Rng init(1);
  AffContext model(class_config(), init);
  model.train(false);
  const Scene s = make_scene(0);
  const AffordanceMaps maps = model.infer(s.image, 1.0f, kHeight, kWidth);
  ASSERT_FALSE(maps.detections.empty()) << "score threshold 0: the untrained net keeps its top boxes";
  for (const Detection& d : maps.detections) {
    EXPECT_GE(d.category, 0);
    EXPECT_LT(d.category, kNumObjectCategories);
    EXPECT_GT(d.score, 0.f);
    EXPECT_LE(d.score, 1.f);
  }

  AffContextConfig objectness = class_config();
  objectness.detector = "objectness";
  Rng init2(1);
  AffContext agnostic(objectness, init2);
  agnostic.train(false);
  for (const Detection& d : agnostic.infer(s.image, 1.0f, kHeight, kWidth).detections) EXPECT_EQ(d.category, -1);
}

}  // namespace
}  // namespace affctx
