#include "datasets/label_overlay.h"

#include <stdexcept>

#include "datasets/umd_format.h"

namespace affctx::datasets {

cv::Mat render_label_overlay(const cv::Mat& bgr, const cv::Mat& label) {
  if (label.type() != CV_8UC1) throw std::invalid_argument("render_label_overlay: the label map must be CV_8UC1");
  cv::Mat out;
  if (bgr.empty()) {
    out = cv::Mat(label.size(), CV_8UC3, cv::Scalar(128, 128, 128));
  } else {
    if (bgr.type() != CV_8UC3 || bgr.size() != label.size())
      throw std::invalid_argument("render_label_overlay: the image must be CV_8UC3 of the label map's size");
    out = bgr.clone();
  }
  const auto& colours = affordance_colours_rgb();
  for (int y = 0; y < label.rows; ++y) {
    const uint8_t* l = label.ptr<uint8_t>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < label.cols; ++x) {
      if (l[x] == 0 || l[x] >= kNumLabels) continue;
      const Rgb& c = colours[l[x]];
      for (int ch = 0; ch < 3; ++ch) o[x][ch] = static_cast<uint8_t>((o[x][ch] + c[2 - ch] + 1) / 2);
    }
  }
  return out;
}

}  // namespace affctx::datasets
