#include "layers/anchor_targets.h"

#include <stdexcept>
#include <string>

#include "layers/sampling.h"

namespace affctx {

namespace {

// Ignores (label -1) a random subset of the anchors carrying `label` so that at most `keep` remain.
void subsample(std::vector<int>& labels, int label, int keep, Rng& rng) {
  std::vector<int> pool;
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == label) pool.push_back(static_cast<int>(i));
  if (static_cast<int>(pool.size()) <= keep) return;
  for (int i : sample_without_replacement(pool, static_cast<int>(pool.size()) - keep, rng)) labels[i] = -1;
}

}  // namespace

AnchorTargets compute_anchor_targets(const std::vector<Box>& anchors, const std::vector<Box>& gt_boxes,
                                     int image_height, int image_width, const AnchorTargetOptions& options,
                                     Rng& rng) {
  if (image_height <= 0 || image_width <= 0)
    throw std::invalid_argument("compute_anchor_targets: bad image size " + std::to_string(image_height) + "x" +
                                std::to_string(image_width));
  const int64_t n = static_cast<int64_t>(anchors.size());
  AnchorTargets t;
  t.labels.assign(anchors.size(), -1);
  t.bbox_targets = Tensor({n, 4});
  t.inside_weights = Tensor({n, 4});
  t.outside_weights = Tensor({n, 4});

  // Only anchors entirely inside the image (give or take allowed_border) take part.
  const float border = static_cast<float>(options.allowed_border);
  std::vector<int> inside;
  std::vector<Box> inside_boxes;
  for (int64_t i = 0; i < n; ++i) {
    const Box& a = anchors[i];
    if (a[0] >= -border && a[1] >= -border && a[2] < image_width + border && a[3] < image_height + border) {
      inside.push_back(static_cast<int>(i));
      inside_boxes.push_back(a);
    }
  }
  if (inside.empty()) return t;

  const Eigen::MatrixXf iou = box_iou(inside_boxes, gt_boxes);  // [inside, G]
  const int num_gt = static_cast<int>(gt_boxes.size());
  std::vector<int> best_gt(inside.size(), -1);
  std::vector<float> best_iou(inside.size(), 0.0f);
  for (size_t k = 0; k < inside.size(); ++k) {
    if (num_gt > 0) best_iou[k] = iou.row(k).maxCoeff(&best_gt[k]);
  }
  std::vector<int>& labels = t.labels;
  if (!options.clobber_positives)
    for (size_t k = 0; k < inside.size(); ++k)
      if (best_iou[k] < options.negative_iou) labels[inside[k]] = 0;
  // Every gt box gets its best anchor(s), ties included, even below positive_iou: no object goes unlearnt.
  for (int g = 0; g < num_gt; ++g) {
    const float gt_best = iou.col(g).maxCoeff();
    if (gt_best <= 0.0f) continue;
    for (size_t k = 0; k < inside.size(); ++k)
      if (iou(k, g) == gt_best) labels[inside[k]] = 1;
  }
  for (size_t k = 0; k < inside.size(); ++k)
    if (num_gt > 0 && best_iou[k] >= options.positive_iou) labels[inside[k]] = 1;
  if (options.clobber_positives)
    for (size_t k = 0; k < inside.size(); ++k)
      if (best_iou[k] < options.negative_iou) labels[inside[k]] = 0;

  const int max_positive = static_cast<int>(options.fg_fraction * options.batch_size);
  subsample(labels, 1, max_positive, rng);
  int num_positive = 0;
  for (int l : labels) num_positive += (l == 1);
  subsample(labels, 0, options.batch_size - num_positive, rng);
  int num_negative = 0;
  for (int l : labels) num_negative += (l == 0);
  t.num_positive = num_positive;
  t.num_negative = num_negative;

  const int num_sampled = num_positive + num_negative;
  const float outside = num_sampled > 0 ? 1.0f / static_cast<float>(num_sampled) : 0.0f;
  for (size_t k = 0; k < inside.size(); ++k) {
    const int i = inside[k];
    if (labels[i] < 0) continue;
    float* ow = t.outside_weights.data() + 4 * static_cast<int64_t>(i);
    for (int c = 0; c < 4; ++c) ow[c] = outside;
    if (labels[i] == 1) {
      const BoxDelta d = encode_box(anchors[i], gt_boxes[best_gt[k]]);
      float* bt = t.bbox_targets.data() + 4 * static_cast<int64_t>(i);
      float* iw = t.inside_weights.data() + 4 * static_cast<int64_t>(i);
      for (int c = 0; c < 4; ++c) {
        bt[c] = d[c];
        iw[c] = 1.0f;
      }
    }
  }
  return t;
}

}  // namespace affctx
