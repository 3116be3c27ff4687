// The RPN's proposal layer (py-faster-rcnn's proposal_layer): turns objectness and deltas at every anchor into a
// short list of object boxes for the second stage. Not differentiated (proposals are constants to the heads).
#pragma once

#include <vector>

#include "autograd/tensor.h"
#include "layers/boxes.h"

namespace affctx {

struct ProposalOptions {
  int pre_nms_top_n = 12000;  // highest-scoring boxes kept before NMS (< 0: all)
  int post_nms_top_n = 2000;  // kept after NMS (< 0: all)
  float nms_threshold = 0.7f;
  float min_size = 16.0f;     // in pixels of the original image; multiplied by image_scale
  static ProposalOptions training() { return {12000, 2000, 0.7f, 16.0f}; }
  static ProposalOptions testing() { return {6000, 1000, 0.7f, 16.0f}; }
};

struct Proposals {
  std::vector<Box> boxes;     // [P], clipped to the image, highest score first
  std::vector<float> scores;  // [P] objectness probabilities
};

// fg_probs: object probabilities, [H*W*A] in the anchor layout of layers/anchors.h (any shape with that many
// elements, e.g. softmax of logits [H*W*A, 2] column 1); deltas: [H*W*A, 4] (any shape with 4x as many);
// anchors: shift_anchors(...) of the same map. image_scale is the factor the input image was resized by.
// Decodes every anchor, clips, drops boxes narrower or shorter than min_size * image_scale (and non-finite
// ones), keeps the pre_nms_top_n best, applies NMS, keeps post_nms_top_n.
Proposals generate_proposals(const Tensor& fg_probs, const Tensor& deltas, const std::vector<Box>& anchors,
                             int image_height, int image_width, float image_scale,
                             const ProposalOptions& options);

}  // namespace affctx
