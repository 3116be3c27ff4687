#include "layers/boxes.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace affctx {

namespace {
// Detectron's BBOX_XFORM_CLIP: no box grows more than 1000/16 times in one step.
const float kMaxLogScale = std::log(1000.0f / 16.0f);
}  // namespace

cv::Rect box_pixels(const Box& b, int width, int height) {
  const int x1 = std::max(0, static_cast<int>(std::floor(b[0]))), y1 = std::max(0, static_cast<int>(std::floor(b[1])));
  const int x2 = std::min(width - 1, static_cast<int>(std::floor(b[2])));
  const int y2 = std::min(height - 1, static_cast<int>(std::floor(b[3])));
  if (x2 < x1 || y2 < y1) return {};
  return {x1, y1, x2 - x1 + 1, y2 - y1 + 1};
}

float box_iou(const Box& a, const Box& b) {
  const float area_a = box_area(a), area_b = box_area(b);
  if (box_width(a) <= 0 || box_height(a) <= 0 || box_width(b) <= 0 || box_height(b) <= 0) return 0.0f;
  const float iw = std::min(a[2], b[2]) - std::max(a[0], b[0]) + 1.0f;
  const float ih = std::min(a[3], b[3]) - std::max(a[1], b[1]) + 1.0f;
  if (iw <= 0 || ih <= 0) return 0.0f;
  const float inter = iw * ih;
  return inter / (area_a + area_b - inter);
}

Eigen::MatrixXf box_iou(const std::vector<Box>& a, const std::vector<Box>& b) {
  Eigen::MatrixXf iou(static_cast<Eigen::Index>(a.size()), static_cast<Eigen::Index>(b.size()));
  for (size_t j = 0; j < b.size(); ++j)
    for (size_t i = 0; i < a.size(); ++i) iou(i, j) = box_iou(a[i], b[j]);
  return iou;
}

BoxDelta BoxNormalization::normalize(const BoxDelta& d) const {
  BoxDelta out;
  for (int k = 0; k < 4; ++k) out[k] = (d[k] - means[k]) / stds[k];
  return out;
}

BoxDelta BoxNormalization::denormalize(const BoxDelta& d) const {
  BoxDelta out;
  for (int k = 0; k < 4; ++k) out[k] = d[k] * stds[k] + means[k];
  return out;
}

BoxDelta encode_box(const Box& reference, const Box& target) {
  const float rw = box_width(reference), rh = box_height(reference);
  const float tw = box_width(target), th = box_height(target);
  if (!(rw > 0 && rh > 0 && tw > 0 && th > 0))
    throw std::invalid_argument("encode_box: boxes need positive width and height (reference " +
                                std::to_string(rw) + "x" + std::to_string(rh) + ", target " +
                                std::to_string(tw) + "x" + std::to_string(th) + ")");
  const float rcx = reference[0] + 0.5f * rw, rcy = reference[1] + 0.5f * rh;
  const float tcx = target[0] + 0.5f * tw, tcy = target[1] + 0.5f * th;
  return {(tcx - rcx) / rw, (tcy - rcy) / rh, std::log(tw / rw), std::log(th / rh)};
}

Box decode_box(const Box& reference, const BoxDelta& delta) {
  const float rw = box_width(reference), rh = box_height(reference);
  const float rcx = reference[0] + 0.5f * rw, rcy = reference[1] + 0.5f * rh;
  const float cx = delta[0] * rw + rcx, cy = delta[1] * rh + rcy;
  const float w = std::exp(std::min(delta[2], kMaxLogScale)) * rw;
  const float h = std::exp(std::min(delta[3], kMaxLogScale)) * rh;
  return {cx - 0.5f * w, cy - 0.5f * h, cx + 0.5f * w - 1.0f, cy + 0.5f * h - 1.0f};
}

std::vector<BoxDelta> encode_boxes(const std::vector<Box>& references, const std::vector<Box>& targets) {
  if (references.size() != targets.size())
    throw std::invalid_argument("encode_boxes: " + std::to_string(references.size()) + " references but " +
                                std::to_string(targets.size()) + " targets");
  std::vector<BoxDelta> deltas(references.size());
  for (size_t i = 0; i < references.size(); ++i) deltas[i] = encode_box(references[i], targets[i]);
  return deltas;
}

std::vector<Box> decode_boxes(const std::vector<Box>& references, const std::vector<BoxDelta>& deltas) {
  if (references.size() != deltas.size())
    throw std::invalid_argument("decode_boxes: " + std::to_string(references.size()) + " references but " +
                                std::to_string(deltas.size()) + " deltas");
  std::vector<Box> boxes(references.size());
  for (size_t i = 0; i < references.size(); ++i) boxes[i] = decode_box(references[i], deltas[i]);
  return boxes;
}

Box clip_box(const Box& b, int image_height, int image_width) {
  const float max_x = static_cast<float>(image_width - 1), max_y = static_cast<float>(image_height - 1);
  return {std::clamp(b[0], 0.0f, max_x), std::clamp(b[1], 0.0f, max_y), std::clamp(b[2], 0.0f, max_x),
          std::clamp(b[3], 0.0f, max_y)};
}

void clip_boxes(std::vector<Box>& boxes, int image_height, int image_width) {
  for (Box& b : boxes) b = clip_box(b, image_height, image_width);
}

}  // namespace affctx
