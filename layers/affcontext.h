// AffContext (Chu, Xu, Tang, Vela): a category-agnostic two-stage affordance detector.
//   image -> VGG-16 -> RPN (proposals) -> RoIAlign -> detection branch (objectness, box, affordance attribute)
//                                      -> RoIAlign -> mask branch with region self-attention -> 8-channel masks
// One class serves every variant of the paper's tables (attention / attribute on or off, CE or ranked KL mask
// loss, Multi); forward_train() returns the weighted loss terms, infer() the full-image affordance maps.
#pragma once

#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "layers/affcontext_config.h"
#include "layers/boxes.h"
#include "layers/detection_head.h"
#include "layers/mask_branch.h"
#include "layers/rpn_head.h"
#include "layers/vgg16.h"

namespace affctx {

constexpr int kNumAffordances = 7;

// One training image's ground truth, at the network's input resolution.
struct GroundTruth {
  Box box{};                                  // the object's tight box (one object per UMD frame)
  std::array<float, kNumAffordances> attributes{};  // which affordances the object has, in id order 1..7
  cv::Mat label;                              // CV_8UC1, 0 background, 1..7 affordance, 255 ignore
  std::vector<cv::Mat> ranks;                 // 7 x CV_8UC1 rank maps (needed by the ranked and Multi variants)
};

struct LossTerms {
  std::vector<std::pair<std::string, Variable>> terms;  // rpn_cls, rpn_bbox, cls, bbox[, attribute], mask: weighted
  Variable total;
};

struct Detection {
  Box box{};      // in output-map pixels
  float score = 0;
  std::array<int, kNumAffordances> pixels{};  // label-map pixels of each affordance inside the box
};

struct AffordanceMaps {
  cv::Mat label;                          // CV_8UC1 [out_h, out_w]: argmax, background where no detection
  std::vector<cv::Mat> probability;       // 7 x CV_32FC1 [out_h, out_w]: max over overlapping detections
  std::vector<Detection> detections;
};

class AffContext : public Module {
 public:
  AffContext(const AffContextConfig& config, Rng& init_rng);

  // image: [1, 3, H, W] preprocessed; image_scale: the factor the original image was resized by. Samples anchors
  // and RoIs from `rng`; runs dropout when training().
  LossTerms forward_train(const Tensor& image, float image_scale, const GroundTruth& gt, Rng& rng) const;

  // Detections and affordance maps, pasted into an output of out_h x out_w (the original image: boxes are divided
  // by image_scale). Runs without recording a graph.
  AffordanceMaps infer(const Tensor& image, float image_scale, int out_h, int out_w) const;

  const AffContextConfig& config() const { return config_; }

 private:
  AffContextConfig config_;
  std::vector<Box> base_anchors_;
  std::unique_ptr<Vgg16> backbone_;
  std::unique_ptr<RpnHead> rpn_;
  std::unique_ptr<DetectionHead> detection_;
  std::vector<std::unique_ptr<MaskBranch>> masks_;  // one, or one per rank (Multi)
};

}  // namespace affctx
