// Axis-aligned boxes and the Faster R-CNN box parametrisation.
//
// A Box is (x1, y1, x2, y2) in input-image pixels, corners inclusive: the box covers pixels x1..x2, so its width
// is x2 - x1 + 1 (the "+1" convention of py-faster-rcnn, which the AffContext code is built on). Areas, IoU,
// encode, decode and min-size filters all use that width. A BoxDelta is (dx, dy, dw, dh) of bbox_transform:
// centre shifts in units of the reference box's size and log size ratios.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace affctx {

using Box = std::array<float, 4>;       // x1, y1, x2, y2
using BoxDelta = std::array<float, 4>;  // dx, dy, dw, dh

inline float box_width(const Box& b) { return b[2] - b[0] + 1.0f; }
inline float box_height(const Box& b) { return b[3] - b[1] + 1.0f; }
inline float box_area(const Box& b) { return box_width(b) * box_height(b); }

// The pixels a box covers in a width x height image: columns floor(x1)..floor(x2) and rows floor(y1)..floor(y2)
// (corners inclusive), clipped to the image; empty when the box lies outside it.
cv::Rect box_pixels(const Box& b, int width, int height);

// IoU of every pair: a [N] x b [M] -> [N, M], entry (i, j) = IoU(a[i], b[j]); 0 where the boxes do not overlap.
// Degenerate boxes (width or height <= 0) have IoU 0 with everything.
Eigen::MatrixXf box_iou(const std::vector<Box>& a, const std::vector<Box>& b);
float box_iou(const Box& a, const Box& b);

// Target normalisation of Fast R-CNN's box regression (BBOX_NORMALIZE_TARGETS_PRECOMPUTED): the network learns
// (delta - mean) / std. The default is the public code's (0,0,0,0) / (0.1,0.1,0.2,0.2); identity() for the RPN,
// whose targets are not normalised.
struct BoxNormalization {
  std::array<float, 4> means{0.f, 0.f, 0.f, 0.f};
  std::array<float, 4> stds{0.1f, 0.1f, 0.2f, 0.2f};
  static BoxNormalization identity() { return {{0.f, 0.f, 0.f, 0.f}, {1.f, 1.f, 1.f, 1.f}}; }
  BoxDelta normalize(const BoxDelta& d) const;    // (d - mean) / std
  BoxDelta denormalize(const BoxDelta& d) const;  // d * std + mean
};

// bbox_transform: the delta that moves `reference` (an anchor or RoI) onto `target`. Both need positive size.
BoxDelta encode_box(const Box& reference, const Box& target);
// bbox_transform_inv: applies `delta` to `reference`. decode_box(r, encode_box(r, t)) == t (up to rounding):
// x2 = centre + w/2 - 1, consistent with the +1 width. (py-faster-rcnn's bbox_transform_inv omits the "- 1", so
// its decoded boxes are one pixel wider than what it encoded; Detectron fixed this, and so do we.)
// dw and dh are clamped to log(1000/16) first, as in Detectron, so an untrained head cannot overflow exp.
Box decode_box(const Box& reference, const BoxDelta& delta);

// Elementwise over equal-length lists.
std::vector<BoxDelta> encode_boxes(const std::vector<Box>& references, const std::vector<Box>& targets);
std::vector<Box> decode_boxes(const std::vector<Box>& references, const std::vector<BoxDelta>& deltas);

// Clips to the image: x into [0, width-1], y into [0, height-1].
Box clip_box(const Box& b, int image_height, int image_width);
void clip_boxes(std::vector<Box>& boxes, int image_height, int image_width);

}  // namespace affctx
