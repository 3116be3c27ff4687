// Mask-branch training targets: the ground truth of each foreground RoI at the mask resolution.
//
// Inputs are full images at the network's input resolution. A label map is CV_8UC1 with 0 background, 1..7 the
// affordances, 255 ignore. Rank maps (ranked variants) are 7 CV_8UC1 maps, one per affordance 1..7: 0 where the
// affordance is absent, r >= 1 its rank at that pixel (1 first), 255 ignore. Each RoI (in the box convention of
// layers/boxes.h, rounded to whole pixels) is cropped, pixels outside its object's gt box become background (or,
// with ignore_outside_box, are ignored: the public code's -1; model.mask_outside_box), and
// the crop is resized by nearest neighbour to M x M (cv::INTER_NEAREST_EXACT: each mask pixel takes the crop pixel
// under its centre, the lower one on a tie; plain INTER_NEAREST drifts towards the top-left on odd ratios).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "autograd/tensor.h"
#include "layers/boxes.h"

namespace affctx {

// rois[i] is a foreground RoI and object_boxes[i] the gt box it was matched to (ProposalTargets::gt_index).
// Returns [R*M*M] labels, row-major over (roi, y, x), values 0..7 or -1 (ignore): the labels of
// softmax_cross_entropy(logits [R, 8, M, M], labels, -1). Throws naming the value if the map holds one > 7
// other than 255.
std::vector<int> compute_mask_labels(const cv::Mat& label_map, const std::vector<Box>& rois,
                                     const std::vector<Box>& object_boxes, int mask_size,
                                     bool ignore_outside_box = false);

// Ranked variant: [R, 8, M, M] per-pixel target distributions for soft_cross_entropy / kl_div along axis 1.
// Affordance a at rank r weighs 2^-r, normalised over the affordances present; a pixel with none is background
// (channel 0 = 1); a pixel that is 255 in any rank map is ignored (all 8 channels 0).
Tensor compute_ranked_mask_targets(const std::vector<cv::Mat>& rank_maps, const std::vector<Box>& rois,
                                   const std::vector<Box>& object_boxes, int mask_size,
                                   bool ignore_outside_box = false);

}  // namespace affctx
