#include "layers/proposals.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "layers/nms.h"

namespace affctx {

Proposals generate_proposals(const Tensor& fg_probs, const Tensor& deltas, const std::vector<Box>& anchors,
                             int image_height, int image_width, float image_scale,
                             const ProposalOptions& options) {
  const int64_t n = static_cast<int64_t>(anchors.size());
  if (fg_probs.numel() != n || deltas.numel() != 4 * n)
    throw std::invalid_argument("generate_proposals: " + std::to_string(n) + " anchors but fg_probs " +
                                shape_str(fg_probs.shape()) + " and deltas " + shape_str(deltas.shape()) +
                                " (need " + std::to_string(n) + " and " + std::to_string(4 * n) + " elements)");
  if (image_height <= 0 || image_width <= 0)
    throw std::invalid_argument("generate_proposals: bad image size " + std::to_string(image_height) + "x" +
                                std::to_string(image_width));
  const float min_size = options.min_size * image_scale;
  std::vector<Box> boxes;
  std::vector<float> scores;
  boxes.reserve(anchors.size());
  scores.reserve(anchors.size());
  for (int64_t i = 0; i < n; ++i) {
    const float* d = deltas.data() + 4 * i;
    const Box b = clip_box(decode_box(anchors[i], {d[0], d[1], d[2], d[3]}), image_height, image_width);
    const float score = fg_probs[i];
    // NaN boxes or scores fail these comparisons and drop out.
    if (!(box_width(b) >= min_size && box_height(b) >= min_size) || !std::isfinite(score)) continue;
    boxes.push_back(b);
    scores.push_back(score);
  }

  const std::vector<int> order = top_n_by_score(scores, options.pre_nms_top_n);
  std::vector<Box> top_boxes(order.size());
  std::vector<float> top_scores(order.size());
  for (size_t k = 0; k < order.size(); ++k) {
    top_boxes[k] = boxes[order[k]];
    top_scores[k] = scores[order[k]];
  }
  Proposals out;
  for (int k : nms(top_boxes, top_scores, options.nms_threshold, options.post_nms_top_n)) {
    out.boxes.push_back(top_boxes[k]);
    out.scores.push_back(top_scores[k]);
  }
  return out;
}

}  // namespace affctx
