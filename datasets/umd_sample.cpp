#include "datasets/umd_sample.h"

#include <algorithm>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace affctx::datasets {

UmdSample flip_sample(const UmdSample& sample) {
  UmdSample out = sample;
  // The copy shares the maps' pixels with `sample`; new buffers keep cv::flip from writing into the original.
  out.label = cv::Mat();
  const int h = sample.height(), w = sample.width();
  out.image = Tensor(sample.image.shape());
  for (int k = 0; k < 3; ++k) {
    // Views of channel k of the [3, H, W] storage; cv::flip writes into the new tensor directly.
    const cv::Mat src(h, w, CV_32F, const_cast<float*>(sample.image.data()) + static_cast<size_t>(k) * h * w);
    cv::Mat dst(h, w, CV_32F, out.image.data() + static_cast<size_t>(k) * h * w);
    cv::flip(src, dst, 1);
  }
  cv::flip(sample.label, out.label, 1);
  out.ranks.assign(sample.ranks.size(), cv::Mat());
  for (size_t k = 0; k < sample.ranks.size(); ++k) cv::flip(sample.ranks[k], out.ranks[k], 1);
  out.box = flip_box(sample.box, w);
  out.flipped = !sample.flipped;
  return out;
}

UmdSample zoom_sample(const UmdSample& sample, float factor) {
  if (!(factor > 0.f)) throw std::invalid_argument("zoom_sample: factor must be > 0");
  if (factor == 1.f) return sample;
  UmdSample out = sample;
  const int h = sample.height(), w = sample.width();
  const float cx = 0.5f * (sample.box[0] + sample.box[2]), cy = 0.5f * (sample.box[1] + sample.box[3]);
  // Output pixel p shows input pixel c + (p - c) / factor. Pixel centres sit at integer coordinates in OpenCV and
  // at +0.5 in the box convention, hence the half-pixel shifts.
  const double tx = (cx - 0.5) * (1.0 - factor), ty = (cy - 0.5) * (1.0 - factor);
  const cv::Mat forward = (cv::Mat_<double>(2, 3) << factor, 0.0, tx, 0.0, factor, ty);
  out.image = Tensor(sample.image.shape());
  for (int k = 0; k < 3; ++k) {
    const cv::Mat src(h, w, CV_32F, const_cast<float*>(sample.image.data()) + static_cast<size_t>(k) * h * w);
    cv::Mat dst(h, w, CV_32F, out.image.data() + static_cast<size_t>(k) * h * w);
    cv::warpAffine(src, dst, forward, dst.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  const auto warp_map = [&](const cv::Mat& map) {
    cv::Mat zoomed;
    cv::warpAffine(map, zoomed, forward, map.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
    return zoomed;
  };
  out.label = warp_map(sample.label);
  for (size_t k = 0; k < sample.ranks.size(); ++k) out.ranks[k] = warp_map(sample.ranks[k]);
  const auto map_x = [&](float x) { return std::clamp(cx + (x - cx) * factor, 0.f, static_cast<float>(w)); };
  const auto map_y = [&](float y) { return std::clamp(cy + (y - cy) * factor, 0.f, static_cast<float>(h)); };
  out.box = {map_x(sample.box[0]), map_y(sample.box[1]), map_x(sample.box[2]), map_y(sample.box[3])};
  out.attributes = attributes_present(out.label);
  out.scale = sample.scale * factor;
  return out;
}

}  // namespace affctx::datasets
