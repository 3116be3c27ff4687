// One preprocessed UMD frame as the trainer and the evaluator take it: the network input, the label and rank
// maps at the input's size, the object's box and its affordance attributes, and how it was made from the
// original frame (scale, flip, original size) so results can be mapped back to full resolution.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "autograd/tensor.h"
#include "datasets/preprocess.h"

namespace affctx::datasets {

struct UmdSample {
  std::string id;  // "mug_01_00000042"
  std::string category;
  int category_index = 0;
  Tensor image;                // [3, H, W] float: (depth - 144, G - 115.95, R - 122.77), resized (and flipped)
  cv::Mat label;               // CV_8U HxW, 0..7 (nearest-neighbour resized)
  std::vector<cv::Mat> ranks;  // 7 x CV_8U HxW; index k-1 = affordance k; 0 absent, 1 top rank
  Box box{};                   // x1, y1, x2, y2 in input pixels (see preprocess.h for the convention)
  std::array<float, 7> attributes{};  // grasp, cut, scoop, contain, pound, support, wrap-grasp present
  float scale = 1.f;                  // input pixels per original pixel
  bool flipped = false;
  int original_width = 0, original_height = 0;

  int height() const { return label.rows; }
  int width() const { return label.cols; }
};

// The same sample mirrored left-right: image, maps and box (flipped toggles).
UmdSample flip_sample(const UmdSample& sample);

// The same sample zoomed by `factor` about the centre of its box, at the same size: the image bilinear (outside
// the original, 0, i.e. the channel means), the maps nearest-neighbour, the box mapped exactly and clipped to the
// image, the attributes re-read from the zoomed label (a zoom-in can crop a part off) and `scale` multiplied by
// the factor. Scale augmentation for training (data.scale_jitter); factor 1 returns a copy. factor must be > 0.
UmdSample zoom_sample(const UmdSample& sample, float factor);

// The original-resolution maps of a frame, for evaluation at full size.
struct FullResolutionLabels {
  cv::Mat label;               // CV_8U original HxW
  std::vector<cv::Mat> ranks;  // 7 x CV_8U original HxW
  Box box{};                   // tight box in original pixels
};

}  // namespace affctx::datasets
