#include "layers/proposal_targets.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "layers/sampling.h"

namespace affctx {

ProposalTargets sample_rois(const std::vector<Box>& proposals, const std::vector<Box>& gt_boxes,
                            const ProposalTargetOptions& options, Rng& rng) {
  if (options.rois_per_image <= 0)
    throw std::invalid_argument("sample_rois: rois_per_image must be positive, got " +
                                std::to_string(options.rois_per_image));
  std::vector<Box> candidates = proposals;
  candidates.insert(candidates.end(), gt_boxes.begin(), gt_boxes.end());

  const Eigen::MatrixXf iou = box_iou(candidates, gt_boxes);  // [P+G, G]
  std::vector<int> assignment(candidates.size(), -1);
  std::vector<float> best_iou(candidates.size(), 0.0f);
  std::vector<int> fg_pool, bg_pool;
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (!gt_boxes.empty()) best_iou[i] = iou.row(i).maxCoeff(&assignment[i]);
    if (!gt_boxes.empty() && best_iou[i] >= options.fg_iou) fg_pool.push_back(static_cast<int>(i));
    else if (best_iou[i] < options.bg_iou_hi && best_iou[i] >= options.bg_iou_lo)
      bg_pool.push_back(static_cast<int>(i));
  }

  const int rois = options.rois_per_image;
  const int fg_share = static_cast<int>(std::round(options.fg_fraction * rois));
  std::vector<int> fg, bg;
  if (!fg_pool.empty() && !bg_pool.empty()) {
    fg = sample_without_replacement(fg_pool, std::min<int>(fg_share, static_cast<int>(fg_pool.size())), rng);
    const int bg_count = rois - static_cast<int>(fg.size());
    bg = static_cast<int>(bg_pool.size()) >= bg_count ? sample_without_replacement(bg_pool, bg_count, rng)
                                                       : sample_with_replacement(bg_pool, bg_count, rng);
  } else if (!fg_pool.empty()) {
    fg = static_cast<int>(fg_pool.size()) >= rois ? sample_without_replacement(fg_pool, rois, rng)
                                                  : sample_with_replacement(fg_pool, rois, rng);
  } else if (!bg_pool.empty()) {
    bg = static_cast<int>(bg_pool.size()) >= rois ? sample_without_replacement(bg_pool, rois, rng)
                                                  : sample_with_replacement(bg_pool, rois, rng);
  }

  ProposalTargets t;
  t.num_fg = static_cast<int>(fg.size());
  const int64_t r = static_cast<int64_t>(fg.size() + bg.size());
  t.bbox_targets = Tensor({r, 8});
  t.bbox_inside_weights = Tensor({r, 8});
  t.bbox_outside_weights = Tensor({r, 8});
  t.bbox_targets_agnostic = Tensor({r, 4});
  t.bbox_inside_weights_agnostic = Tensor({r, 4});
  t.bbox_outside_weights_agnostic = Tensor({r, 4});
  for (int i : fg) {
    const int64_t row = static_cast<int64_t>(t.rois.size());
    const int g = assignment[i];
    t.rois.push_back(candidates[i]);
    t.labels.push_back(1);
    t.gt_index.push_back(g);
    const BoxDelta d = options.normalization.normalize(encode_box(candidates[i], gt_boxes[g]));
    for (int c = 0; c < 4; ++c) {
      t.bbox_targets[row * 8 + 4 + c] = d[c];
      t.bbox_inside_weights[row * 8 + 4 + c] = 1.0f;
      t.bbox_outside_weights[row * 8 + 4 + c] = 1.0f;
      t.bbox_targets_agnostic[row * 4 + c] = d[c];
      t.bbox_inside_weights_agnostic[row * 4 + c] = 1.0f;
      t.bbox_outside_weights_agnostic[row * 4 + c] = 1.0f;
    }
  }
  for (int i : bg) {
    t.rois.push_back(candidates[i]);
    t.labels.push_back(0);
    t.gt_index.push_back(-1);
  }
  return t;
}

void assign_roi_classes(ProposalTargets& targets, const std::vector<int>& gt_classes, int num_classes) {
  const int64_t rois = static_cast<int64_t>(targets.rois.size());
  const int64_t width = 4 * static_cast<int64_t>(num_classes);
  Tensor bbox_targets({rois, width}), inside({rois, width}), outside({rois, width});
  for (int i = 0; i < targets.num_fg; ++i) {
    const int g = targets.gt_index[i];
    if (g < 0 || static_cast<size_t>(g) >= gt_classes.size())
      throw std::invalid_argument("assign_roi_classes: RoI " + std::to_string(i) + " refers to gt box " +
                                  std::to_string(g) + " but there are classes for " +
                                  std::to_string(gt_classes.size()));
    const int label = gt_classes[g] + 1;
    if (label < 1 || label >= num_classes)
      throw std::invalid_argument("assign_roi_classes: gt box " + std::to_string(g) + " has class " +
                                  std::to_string(gt_classes[g]) + ", outside [0, " + std::to_string(num_classes - 1) +
                                  ")");
    targets.labels[i] = label;
    // [R, 4] agnostic deltas of row i -> [R, 4K] row i, columns 4 * label .. 4 * label + 3.
    for (int c = 0; c < 4; ++c) {
      bbox_targets[i * width + 4 * label + c] = targets.bbox_targets_agnostic[i * 4 + c];
      inside[i * width + 4 * label + c] = targets.bbox_inside_weights_agnostic[i * 4 + c];
      outside[i * width + 4 * label + c] = targets.bbox_outside_weights_agnostic[i * 4 + c];
    }
  }
  targets.bbox_targets = std::move(bbox_targets);
  targets.bbox_inside_weights = std::move(inside);
  targets.bbox_outside_weights = std::move(outside);
}

std::vector<Box> foreground_rois(const ProposalTargets& targets) {
  return std::vector<Box>(targets.rois.begin(), targets.rois.begin() + targets.num_fg);
}

std::vector<Box> foreground_gt_boxes(const ProposalTargets& targets, const std::vector<Box>& gt_boxes) {
  std::vector<Box> boxes;
  boxes.reserve(targets.num_fg);
  for (int i = 0; i < targets.num_fg; ++i) {
    const int g = targets.gt_index[i];
    if (g < 0 || static_cast<size_t>(g) >= gt_boxes.size())
      throw std::invalid_argument("foreground_gt_boxes: RoI " + std::to_string(i) + " refers to gt box " +
                                  std::to_string(g) + " of " + std::to_string(gt_boxes.size()));
    boxes.push_back(gt_boxes[g]);
  }
  return boxes;
}

Tensor gather_foreground_rows(const ProposalTargets& targets, const Tensor& per_gt) {
  check_shape(per_gt.dim() == 2, "gather_foreground_rows", "per_gt " + shape_str(per_gt.shape()) + " must be [G, K]");
  const int64_t k = per_gt.size(1);
  Tensor out({static_cast<int64_t>(targets.num_fg), k});
  for (int i = 0; i < targets.num_fg; ++i) {
    const int g = targets.gt_index[i];
    check_shape(g >= 0 && g < per_gt.size(0), "gather_foreground_rows",
                "RoI " + std::to_string(i) + " refers to gt " + std::to_string(g) + " but per_gt is " +
                    shape_str(per_gt.shape()));
    std::copy(per_gt.data() + g * k, per_gt.data() + (g + 1) * k, out.data() + static_cast<int64_t>(i) * k);
  }
  return out;
}

}  // namespace affctx
