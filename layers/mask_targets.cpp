#include "layers/mask_targets.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace affctx {

namespace {

constexpr int kNumAffordances = 7;
constexpr int kNumChannels = kNumAffordances + 1;  // background + affordances
constexpr uint8_t kIgnore = 255;

void check_inputs(const char* op, const std::vector<Box>& rois, const std::vector<Box>& object_boxes,
                  int mask_size) {
  if (rois.size() != object_boxes.size())
    throw std::invalid_argument(std::string(op) + ": " + std::to_string(rois.size()) + " RoIs but " +
                                std::to_string(object_boxes.size()) + " object boxes");
  if (mask_size <= 0) throw std::invalid_argument(std::string(op) + ": mask_size must be positive");
}

void check_map(const char* op, const cv::Mat& map, const std::string& name) {
  if (map.empty() || map.type() != CV_8UC1)
    throw std::invalid_argument(std::string(op) + ": " + name + " must be a non-empty CV_8UC1 image (got " +
                                (map.empty() ? std::string("empty") : "type " + std::to_string(map.type())) + ")");
}

// The whole-pixel rectangle of `b` (x1..x2 inclusive), clipped to the image; at least one pixel.
cv::Rect pixel_rect(const Box& b, int height, int width) {
  const int x1 = std::clamp(static_cast<int>(std::lround(b[0])), 0, width - 1);
  const int y1 = std::clamp(static_cast<int>(std::lround(b[1])), 0, height - 1);
  const int x2 = std::clamp(static_cast<int>(std::lround(b[2])), x1, width - 1);
  const int y2 = std::clamp(static_cast<int>(std::lround(b[3])), y1, height - 1);
  return cv::Rect(x1, y1, x2 - x1 + 1, y2 - y1 + 1);
}

// map cropped to `roi`, `outside` (0 background, or 255 ignore) outside `object`, resized to M x M by nearest
// neighbour.
cv::Mat crop_to_mask(const cv::Mat& map, const Box& roi, const Box& object, int mask_size, uint8_t outside) {
  const cv::Rect roi_rect = pixel_rect(roi, map.rows, map.cols);
  const cv::Rect keep = roi_rect & pixel_rect(object, map.rows, map.cols);
  cv::Mat crop(roi_rect.size(), CV_8UC1, cv::Scalar(outside));
  if (!keep.empty()) map(keep).copyTo(crop(keep - roi_rect.tl()));
  cv::Mat resized;
  cv::resize(crop, resized, cv::Size(mask_size, mask_size), 0, 0, cv::INTER_NEAREST_EXACT);
  return resized;
}

}  // namespace

std::vector<int> compute_mask_labels(const cv::Mat& label_map, const std::vector<Box>& rois,
                                     const std::vector<Box>& object_boxes, int mask_size, bool ignore_outside_box) {
  const char* op = "compute_mask_labels";
  check_inputs(op, rois, object_boxes, mask_size);
  check_map(op, label_map, "label map");
  const size_t plane = static_cast<size_t>(mask_size) * mask_size;
  std::vector<int> labels(rois.size() * plane);
  for (size_t r = 0; r < rois.size(); ++r) {
    const cv::Mat mask =
        crop_to_mask(label_map, rois[r], object_boxes[r], mask_size, ignore_outside_box ? kIgnore : uint8_t(0));
    int* out = labels.data() + r * plane;
    for (int y = 0; y < mask_size; ++y) {
      const uint8_t* row = mask.ptr<uint8_t>(y);
      for (int x = 0; x < mask_size; ++x) {
        const uint8_t v = row[x];
        if (v == kIgnore) {
          out[y * mask_size + x] = -1;
        } else if (v > kNumAffordances) {
          throw std::invalid_argument(std::string(op) + ": label map holds value " + std::to_string(v) +
                                      " (expected 0..7 or 255 = ignore)");
        } else {
          out[y * mask_size + x] = v;
        }
      }
    }
  }
  return labels;
}

Tensor compute_ranked_mask_targets(const std::vector<cv::Mat>& rank_maps, const std::vector<Box>& rois,
                                   const std::vector<Box>& object_boxes, int mask_size, bool ignore_outside_box) {
  const char* op = "compute_ranked_mask_targets";
  check_inputs(op, rois, object_boxes, mask_size);
  if (rank_maps.size() != kNumAffordances)
    throw std::invalid_argument(std::string(op) + ": need 7 rank maps, got " + std::to_string(rank_maps.size()));
  for (int a = 0; a < kNumAffordances; ++a) {
    check_map(op, rank_maps[a], "rank map " + std::to_string(a + 1));
    if (rank_maps[a].size() != rank_maps[0].size())
      throw std::invalid_argument(std::string(op) + ": rank map " + std::to_string(a + 1) +
                                  " differs in size from rank map 1");
  }
  const int64_t m = mask_size, plane = m * m;
  Tensor target({static_cast<int64_t>(rois.size()), kNumChannels, m, m});
  std::vector<cv::Mat> masks(kNumAffordances);
  for (size_t r = 0; r < rois.size(); ++r) {
    for (int a = 0; a < kNumAffordances; ++a)
      masks[a] = crop_to_mask(rank_maps[a], rois[r], object_boxes[r], mask_size,
                              ignore_outside_box ? kIgnore : uint8_t(0));
    float* out = target.data() + static_cast<int64_t>(r) * kNumChannels * plane;
    for (int64_t p = 0; p < plane; ++p) {
      float weight[kNumAffordances];
      float total = 0.0f;
      bool ignore = false;
      for (int a = 0; a < kNumAffordances; ++a) {
        const uint8_t rank = masks[a].data[p];  // resize output is continuous
        ignore |= (rank == kIgnore);
        weight[a] = rank == 0 ? 0.0f : std::ldexp(1.0f, -static_cast<int>(rank));
        total += weight[a];
      }
      if (ignore) continue;  // all channels stay 0: soft_cross_entropy skips the pixel
      if (total == 0.0f) {
        out[p] = 1.0f;
        continue;
      }
      for (int a = 0; a < kNumAffordances; ++a) out[(a + 1) * plane + p] = weight[a] / total;
    }
  }
  return target;
}

}  // namespace affctx
