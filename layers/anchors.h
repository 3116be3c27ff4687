// RPN anchors: the reference boxes the RPN's deltas and objectness refer to.
//
// Boxes use the +1 width convention of layers/boxes.h. Layout of all anchors of a feature map of H x W positions
// with A anchors per position: position-major, anchor-minor, index = (y * W + x) * A + a. That is the row order
// of an RPN output [1, A*k, H, W] permuted to [H, W, A, k] and reshaped to [H*W*A, k] (k = 4 for deltas; k = 2
// for objectness logits when the head orders its 2A channels anchor-major, channel 2a + c).
#pragma once

#include <vector>

#include "layers/boxes.h"

namespace affctx {

struct AnchorOptions {
  int base_size = 16;                      // the feature stride in input pixels
  std::vector<float> ratios{0.5f, 1.0f, 2.0f};  // height / width
  std::vector<float> scales{2.f, 4.f, 8.f, 16.f, 32.f};
  int num_anchors() const { return static_cast<int>(ratios.size() * scales.size()); }
};

// py-faster-rcnn's generate_anchors: the A = |ratios| * |scales| anchors centred on the base box
// [0, 0, base-1, base-1], ordered ratio-major, scale-minor (a = ratio_index * |scales| + scale_index). Sizes are
// rounded half-to-even as NumPy's round does, so values match the public code exactly.
std::vector<Box> generate_anchors(const AnchorOptions& options = AnchorOptions());

// All anchors of a feature map: base_anchors shifted by (x * stride, y * stride) for every position, in the
// layout above ([H*W*A] boxes).
std::vector<Box> shift_anchors(const std::vector<Box>& base_anchors, int feature_height, int feature_width,
                               int stride = 16);

}  // namespace affctx
