// Second-stage training targets (py-faster-rcnn's proposal_target_layer, category-agnostic): samples the RoIs the
// detection and mask heads train on and gives each its objectness label, box-regression target and, for
// foreground RoIs, the gt box it belongs to (for the attribute and mask targets).
//
// The RoIs are foreground first, then background; there are always exactly rois_per_image of them when any
// candidate exists. When foreground or background runs short, the sampling follows py-faster-rcnn's later
// (tf-faster-rcnn) rule: foreground takes min(its share, what exists), background fills the rest, drawn with
// replacement if too few exist; with no background at all the foreground fills the batch (with replacement if
// needed), and with no foreground the background does.
#pragma once

#include <vector>

#include "core/random.h"
#include "autograd/tensor.h"
#include "layers/boxes.h"

namespace affctx {

struct ProposalTargetOptions {
  int rois_per_image = 36;
  float fg_fraction = 0.25f;
  float fg_iou = 0.5f;    // best IoU >= this: foreground (object)
  float bg_iou_hi = 0.5f; // background: best IoU in [bg_iou_lo, bg_iou_hi)
  float bg_iou_lo = 0.0f;
  BoxNormalization normalization;  // regression targets are normalised by (0,0,0,0) / (0.1,0.1,0.2,0.2)
};

struct ProposalTargets {
  std::vector<Box> rois;      // [R], foreground first
  std::vector<int> labels;    // [R]: 1 object, 0 background (assign_roi_classes: the object's class)
  std::vector<int> gt_index;  // [R]: index into gt_boxes of a foreground RoI's box, -1 for background
  int num_fg = 0;             // rois[0, num_fg) are foreground
  // Class-specific layout of the public code: 2 classes x 4, the object's deltas in columns 4..7 (after
  // assign_roi_classes: K classes x 4, in columns 4k..4k+3 of the RoI's class k).
  Tensor bbox_targets;          // [R, 8], normalised deltas; 0 for background and in the background columns
  Tensor bbox_inside_weights;   // [R, 8]: 1 in columns 4..7 of foreground RoIs
  Tensor bbox_outside_weights;  // [R, 8]: equal to the inside weights (py-faster-rcnn)
  // Class-agnostic layout: the same deltas in 4 columns.
  Tensor bbox_targets_agnostic;         // [R, 4]
  Tensor bbox_inside_weights_agnostic;  // [R, 4]: 1 for foreground RoIs
  Tensor bbox_outside_weights_agnostic; // [R, 4]
};

// proposals: the RPN's boxes; gt_boxes: the image's object boxes (appended to the candidates, so every gt box can
// be sampled as a foreground RoI). Returns no RoIs only when there are neither proposals nor gt boxes.
ProposalTargets sample_rois(const std::vector<Box>& proposals, const std::vector<Box>& gt_boxes,
                            const ProposalTargetOptions& options, Rng& rng);

// The class-aware form of the targets (py-faster-rcnn's proposal_target_layer with object classes), for a
// detector of num_classes logits (0 background): each foreground RoI's label becomes gt_classes[g] + 1 for its gt
// box g, and the class-specific box targets and weights are laid out again as [R, 4 * num_classes] with its deltas
// in that class's four columns. Background RoIs and the class-agnostic targets are unchanged. Throws
// std::invalid_argument unless gt_classes has one class in [0, num_classes - 1) per gt box.
void assign_roi_classes(ProposalTargets& targets, const std::vector<int>& gt_classes, int num_classes);

// The foreground RoIs (rois[0, num_fg)) and, for each, the gt box it belongs to: the inputs of the mask targets.
std::vector<Box> foreground_rois(const ProposalTargets& targets);
std::vector<Box> foreground_gt_boxes(const ProposalTargets& targets, const std::vector<Box>& gt_boxes);
// Per-gt rows [G, K] (e.g. the 7 affordance attributes of each object) gathered for the foreground RoIs:
// [num_fg, K], row i = per_gt[gt_index[i]]: the attribute head's targets.
Tensor gather_foreground_rows(const ProposalTargets& targets, const Tensor& per_gt);

}  // namespace affctx
