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
  std::vector<char> suppressed(boxes.size(), 0);
  std::vector<int> keep;
  for (size_t oi = 0; oi < order.size(); ++oi) {
    if (max_keep >= 0 && static_cast<int>(keep.size()) >= max_keep) break;
    const int i = order[oi];
    if (suppressed[i]) continue;
    keep.push_back(i);
    for (size_t oj = oi + 1; oj < order.size(); ++oj) {
      const int j = order[oj];
      if (!suppressed[j] && box_iou(boxes[i], boxes[j]) > iou_threshold) suppressed[j] = 1;
    }
  }
  return keep;
}

}  // namespace affctx
