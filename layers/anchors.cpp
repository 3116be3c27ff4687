#include "layers/anchors.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace affctx {

namespace {

// (w, h) centred on (cx, cy) as an inclusive box: py-faster-rcnn's _mkanchors.
Box make_anchor(float w, float h, float cx, float cy) {
  return {cx - 0.5f * (w - 1.0f), cy - 0.5f * (h - 1.0f), cx + 0.5f * (w - 1.0f), cy + 0.5f * (h - 1.0f)};
}

}  // namespace

std::vector<Box> generate_anchors(const AnchorOptions& options) {
  if (options.base_size <= 0 || options.ratios.empty() || options.scales.empty())
    throw std::invalid_argument("generate_anchors: base_size must be positive and ratios, scales non-empty");
  const float base = static_cast<float>(options.base_size);
  const float cx = 0.5f * (base - 1.0f), cy = cx;
  const double area = static_cast<double>(base) * base;
  std::vector<Box> anchors;
  anchors.reserve(options.ratios.size() * options.scales.size());
  for (float ratio : options.ratios) {
    if (!(ratio > 0)) throw std::invalid_argument("generate_anchors: ratio " + std::to_string(ratio) + " <= 0");
    // std::nearbyint rounds half to even in the default rounding mode, like np.round.
    const double ratio_w = std::nearbyint(std::sqrt(area / ratio));
    const double ratio_h = std::nearbyint(ratio_w * ratio);
    for (float scale : options.scales)
      anchors.push_back(make_anchor(static_cast<float>(ratio_w * scale), static_cast<float>(ratio_h * scale), cx, cy));
  }
  return anchors;
}

std::vector<Box> shift_anchors(const std::vector<Box>& base_anchors, int feature_height, int feature_width,
                               int stride) {
  if (feature_height < 0 || feature_width < 0 || stride <= 0)
    throw std::invalid_argument("shift_anchors: bad feature map " + std::to_string(feature_height) + "x" +
                                std::to_string(feature_width) + " or stride " + std::to_string(stride));
  std::vector<Box> anchors;
  anchors.reserve(static_cast<size_t>(feature_height) * feature_width * base_anchors.size());
  for (int y = 0; y < feature_height; ++y) {
    for (int x = 0; x < feature_width; ++x) {
      const float sx = static_cast<float>(x * stride), sy = static_cast<float>(y * stride);
      for (const Box& a : base_anchors) anchors.push_back({a[0] + sx, a[1] + sy, a[2] + sx, a[3] + sy});
    }
  }
  return anchors;
}

}  // namespace affctx
