#include "layers/nms.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace affctx {

namespace {

// Descending score, NaN last, stable on index.
bool higher_score(const std::vector<float>& scores, int i, int j) {
  const float a = scores[i], b = scores[j];
  if (std::isnan(a) || std::isnan(b)) return !std::isnan(a) && std::isnan(b);
  return a > b;
}

}  // namespace

std::vector<int> top_n_by_score(const std::vector<float>& scores, int top_n) {
  std::vector<int> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  const auto cmp = [&](int i, int j) { return higher_score(scores, i, j); };
  if (top_n >= 0 && static_cast<size_t>(top_n) < order.size()) {
    std::partial_sort(order.begin(), order.begin() + top_n, order.end(),
                      [&](int i, int j) { return cmp(i, j) || (!cmp(j, i) && i < j); });
    order.resize(top_n);
  } else {
    std::stable_sort(order.begin(), order.end(), cmp);
  }
  return order;
}

std::vector<int> nms(const std::vector<Box>& boxes, const std::vector<float>& scores, float iou_threshold,
                     int max_keep) {
  if (boxes.size() != scores.size())
    throw std::invalid_argument("nms: " + std::to_string(boxes.size()) + " boxes but " +
                                std::to_string(scores.size()) + " scores");
  const std::vector<int> order = top_n_by_score(scores, -1);
  // Boxes gathered in score order into flat arrays with their areas: the inner loop is the whole cost
  // (up to 12000 x 2000 pairs for the RPN) and vectorises over these.
  const size_t n = order.size();
  std::vector<float> x1(n), y1(n), x2(n), y2(n), area(n);
  for (size_t k = 0; k < n; ++k) {
    const Box& b = boxes[order[k]];
    x1[k] = b[0];
    y1[k] = b[1];
    x2[k] = b[2];
    y2[k] = b[3];
    area[k] = box_width(b) > 0 && box_height(b) > 0 ? box_area(b) : 0.0f;
  }
  std::vector<char> suppressed(n, 0);
  std::vector<int> keep;
  for (size_t i = 0; i < n; ++i) {
    if (max_keep >= 0 && static_cast<int>(keep.size()) >= max_keep) break;
    if (suppressed[i]) continue;
    keep.push_back(order[i]);
    if (area[i] <= 0) continue;  // a degenerate box overlaps nothing (box_iou's rule)
    for (size_t j = i + 1; j < n; ++j) {
      const float iw = std::min(x2[i], x2[j]) - std::max(x1[i], x1[j]) + 1.0f;
      const float ih = std::min(y2[i], y2[j]) - std::max(y1[i], y1[j]) + 1.0f;
      const float inter = std::max(iw, 0.0f) * std::max(ih, 0.0f);
      // IoU > t  <=>  inter > t * union, without a division; a degenerate j has area 0 and inter 0.
      if (inter > iou_threshold * (area[i] + area[j] - inter) && area[j] > 0) suppressed[j] = 1;
    }
  }
  return keep;
}

}  // namespace affctx
