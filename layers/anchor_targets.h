// RPN training targets (py-faster-rcnn's anchor_target_layer): which anchors are objects, which are background,
// which are ignored, and the box deltas the positives should regress to.
//
// Everything is in the anchor layout of layers/anchors.h: row (y * W + x) * A + a. The RPN head's outputs line up
// after permute(0, 2, 3, 1): deltas [1, A*4, H, W] -> [H*W*A, 4]; objectness logits [1, 2A, H, W] (channel
// 2a + c) -> [H*W*A, 2]. Then
//   rpn_cls  = softmax_cross_entropy(logits [H*W*A, 2], labels, ignore -1)        (mean over the sampled)
//   rpn_bbox = smooth_l1(deltas [H*W*A, 4], targets, sigma 3, inside_w, outside_w) (normaliser 1)
#pragma once

#include <vector>

#include "core/random.h"
#include "autograd/tensor.h"
#include "layers/boxes.h"

namespace affctx {

struct AnchorTargetOptions {
  float positive_iou = 0.7f;  // IoU >= this with some gt box: object
  float negative_iou = 0.3f;  // best IoU < this: background
  int batch_size = 256;       // anchors sampled per image
  float fg_fraction = 0.5f;   // at most this share of the batch is positive
  int allowed_border = 0;     // anchors reaching further than this outside the image are ignored
  bool clobber_positives = false;  // py-faster-rcnn's RPN_CLOBBER_POSITIVES: negatives win over best-for-a-box
};

struct AnchorTargets {
  std::vector<int> labels;  // [H*W*A]: 1 object, 0 background, -1 ignored (unsampled, or crossing the border)
  Tensor bbox_targets;      // [H*W*A, 4]: encode_box(anchor, its best gt box), unnormalised; 0 where not positive
  Tensor inside_weights;    // [H*W*A, 4]: 1 for positives, else 0
  Tensor outside_weights;   // [H*W*A, 4]: 1 / (number sampled) for sampled anchors (label >= 0), else 0
  int num_positive = 0;
  int num_negative = 0;
};

// anchors: all anchors of the feature map (shift_anchors); gt_boxes: the image's object boxes (may be empty:
// then every sampled anchor is background). A gt box that overlaps no inside anchor at all claims none (the public
// code would mark every zero-overlap anchor positive). The subsampling draws from `rng`.
AnchorTargets compute_anchor_targets(const std::vector<Box>& anchors, const std::vector<Box>& gt_boxes,
                                     int image_height, int image_width, const AnchorTargetOptions& options,
                                     Rng& rng);

}  // namespace affctx
