// AffContext (Chu, Xu, Tang, Vela): a category-agnostic two-stage affordance detector.
//   image -> VGG-16 -> RPN (proposals) -> RoIAlign -> detection branch (objectness, box, affordance attribute)
//                                      -> RoIAlign -> mask branch with region self-attention -> 8-channel masks
// One class serves every variant of the paper's tables (attention / attribute on or off, CE or ranked KL mask
// loss, Multi), and with model.detector: classes the object-aware AffNet baseline, whose detection branch classifies
// the object's category instead of objectness; forward_train() returns the weighted loss terms, infer() the
// full-image affordance maps.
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
#include "core/affordance.h"
#include "layers/mask_branch.h"
#include "layers/rpn_head.h"
#include "layers/vgg16.h"

namespace affctx {

// One training image's ground truth, at the network's input resolution.
struct GroundTruth {
  Box box{};                                  // the object's tight box (one object per UMD frame)
  int category = -1;                          // its category (kNumObjectCategories; class detectors need it)
  std::array<float, kNumAffordances> attributes{};  // which affordances the object has, in id order 1..7
  cv::Mat label;                              // CV_8UC1, 0 background, 1..7 affordance, 255 ignore
  std::vector<cv::Mat> ranks;                 // 7 x CV_8UC1 rank maps (needed by the ranked and Multi variants)
};

// One training image's weighted loss terms, under the model's names (AffContext::loss_term_names(): rpn_cls,
// rpn_bbox, cls, bbox[, attribute], mask), every name present and in that order. A term the image gives nothing
// to (no foreground RoI: no attribute or mask loss) is undefined and reads 0; `total` is the sum of the others.
struct LossTerms {
  explicit LossTerms(const std::vector<std::string>& names = {});
  std::vector<std::pair<std::string, Variable>> terms;
  Variable total;
  // Adds `weight * value` as term `name` (one of the names, not yet set) and to the total.
  void add(const std::string& name, const Variable& value, double weight);
  // A term's value (0 when the image gave it nothing); std::out_of_range for a name the model does not have.
  double value(const std::string& name) const;
};

struct Detection {
  Box box{};          // in output-map pixels
  float score = 0;    // objectness, or for a class-aware detector the probability of `category`
  int category = -1;  // a class-aware detector's arg-max category (kNumObjectCategories); -1 for objectness
};

// What one forward_train() or infer() call spent in each part, filled when the caller passes a profile: wall
// seconds and the FLOPs of the heavy ops (autograd/flops.h). `targets` is the non-network code: anchor, proposal,
// RoI and mask targets in training; proposals, box decoding, NMS and pasting the masks at inference (no FLOPs).
struct PartCost {
  double seconds = 0;
  double flops = 0;
};
struct ForwardProfile {
  PartCost backbone, rpn, detection, mask, targets, losses;  // detection and mask include their RoIAlign
  int detection_rois = 0;  // RoIs through the detection head (training: sampled; inference: proposals)
  int mask_rois = 0;       // RoIs through the mask branch (training: foreground; inference: detections)
};

struct AffordanceMaps {
  cv::Mat label;                          // CV_8UC1 [out_h, out_w]: argmax, background where no detection
  std::vector<cv::Mat> probability;       // 7 x CV_32FC1 [out_h, out_w]: max over overlapping detections
  // Multi only (empty otherwise): its rank branches combined into one map per affordance for the ranked protocol
  // (combine_rank_probabilities), pasted like `probability`. The label map stays the rank-1 branch's argmax.
  std::vector<cv::Mat> ranked;
  std::vector<Detection> detections;
};

// Multi's rank branches as one ranked map per affordance: probs[r] is branch r+1's softmax [D, 8, M, M] (channel 0
// the background); the result [D, 7, M, M] is min(1, sum_r 2^-r probs[r][:, a+1]) (r from 0): a pixel where the
// affordance is the first-ranked one reads 1, second-ranked 1/2, third 1/4, halving as the ranked score's weights.
Tensor combine_rank_probabilities(const std::vector<Tensor>& probs);

class AffContext : public Module {
 public:
  AffContext(const AffContextConfig& config, Rng& init_rng);

  // image: [1, 3, H, W] preprocessed; image_scale: the factor the original image was resized by. Samples anchors
  // and RoIs from `rng`; runs dropout when training(). A non-null `profile` is reset and filled.
  LossTerms forward_train(const Tensor& image, float image_scale, const GroundTruth& gt, Rng& rng,
                          ForwardProfile* profile = nullptr) const;

  // Detections and affordance maps, pasted into an output of out_h x out_w (the original image: boxes are divided
  // by image_scale). Runs without recording a graph. A non-null `profile` is reset and filled (with both passes'
  // costs when config().test_flip averages the maps of the image and its mirror image).
  AffordanceMaps infer(const Tensor& image, float image_scale, int out_h, int out_w,
                       ForwardProfile* profile = nullptr) const;

  const AffContextConfig& config() const { return config_; }
  // The names of forward_train's loss terms, in order (what a training log's columns are).
  std::vector<std::string> loss_term_names() const;

 private:
  // One inference pass before the argmax: every kept detection's 8 probability maps pasted into its box (max over
  // detections for the affordances, min for the background; background 1 where no box reaches).
  struct PastedMaps {
    cv::Mat background;
    std::vector<cv::Mat> probability;
    std::vector<cv::Mat> ranked;  // Multi only
    std::vector<Detection> detections;
  };
  PastedMaps paste_detections(const Tensor& image, float image_scale, int out_h, int out_w,
                              ForwardProfile* profile) const;

  AffContextConfig config_;
  std::vector<Box> base_anchors_;
  std::unique_ptr<Vgg16> backbone_;
  std::unique_ptr<RpnHead> rpn_;
  std::unique_ptr<DetectionHead> detection_;
  std::vector<std::unique_ptr<MaskBranch>> masks_;  // one, or one per rank (Multi)
};

}  // namespace affctx
