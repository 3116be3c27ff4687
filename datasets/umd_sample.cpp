#include "datasets/umd_sample.h"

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

}  // namespace affctx::datasets
