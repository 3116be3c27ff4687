#include "datasets/umd_sample.h"

#include <algorithm>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace affctx::datasets {

namespace {

// A copy of `sample` whose image planes are image_op(src, dst) and whose label and rank maps are map_op(src, dst).
// Each op writes a new buffer (the plain copy would share, and overwrite, the original's pixels): image planes are
// views of the new [3, H, W] tensor, maps start empty. Box, scale and the rest are copied for the caller to update.
template <typename ImageOp, typename MapOp>
UmdSample remap_pixels(const UmdSample& sample, ImageOp image_op, MapOp map_op) {
  UmdSample out = sample;
  const int h = sample.height(), w = sample.width();
  out.image = Tensor(sample.image.shape());
  for (int k = 0; k < 3; ++k) {
    const cv::Mat src(h, w, CV_32F, const_cast<float*>(sample.image.data()) + static_cast<size_t>(k) * h * w);
    cv::Mat dst(h, w, CV_32F, out.image.data() + static_cast<size_t>(k) * h * w);
    image_op(src, dst);
  }
  out.label = cv::Mat();
  map_op(sample.label, out.label);
  out.ranks.assign(sample.ranks.size(), cv::Mat());
  for (size_t k = 0; k < sample.ranks.size(); ++k) map_op(sample.ranks[k], out.ranks[k]);
  return out;
}

}  // namespace

UmdSample flip_sample(const UmdSample& sample) {
  const auto mirror = [](const cv::Mat& src, cv::Mat& dst) { cv::flip(src, dst, 1); };
  UmdSample out = remap_pixels(sample, mirror, mirror);
  out.box = flip_box(sample.box, sample.width());
  out.flipped = !sample.flipped;
  return out;
}

UmdSample zoom_sample(const UmdSample& sample, float factor) {
  if (!(factor > 0.f)) throw std::invalid_argument("zoom_sample: factor must be > 0");
  if (factor == 1.f) return sample;
  const int h = sample.height(), w = sample.width();
  const float cx = 0.5f * (sample.box[0] + sample.box[2]), cy = 0.5f * (sample.box[1] + sample.box[3]);
  // Output pixel p shows input pixel c + (p - c) / factor. Pixel centres sit at integer coordinates in OpenCV and
  // at +0.5 in the box convention, hence the half-pixel shifts.
  const double tx = (cx - 0.5) * (1.0 - factor), ty = (cy - 0.5) * (1.0 - factor);
  const cv::Mat forward = (cv::Mat_<double>(2, 3) << factor, 0.0, tx, 0.0, factor, ty);
  const auto warp = [&forward](int interpolation) {
    return [&forward, interpolation](const cv::Mat& src, cv::Mat& dst) {
      cv::warpAffine(src, dst, forward, src.size(), interpolation, cv::BORDER_CONSTANT, cv::Scalar(0));
    };
  };
  UmdSample out = remap_pixels(sample, warp(cv::INTER_LINEAR), warp(cv::INTER_NEAREST));
  const auto map_x = [&](float x) { return std::clamp(cx + (x - cx) * factor, 0.f, static_cast<float>(w)); };
  const auto map_y = [&](float y) { return std::clamp(cy + (y - cy) * factor, 0.f, static_cast<float>(h)); };
  out.box = {map_x(sample.box[0]), map_y(sample.box[1]), map_x(sample.box[2]), map_y(sample.box[3])};
  out.attributes = attributes_present(out.label);
  out.scale = sample.scale * factor;
  return out;
}

}  // namespace affctx::datasets
