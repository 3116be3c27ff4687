#include "layers/vgg16.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace affctx {

int vgg16_feature_size(int size) {
  for (int i = 0; i < 4; ++i) size = (size + 1) / 2;
  return size;
}

Vgg16::Vgg16(double width, double input_std, Rng& rng) {
  const int base[5] = {64, 128, 256, 512, 512};
  const int depth[5] = {2, 2, 3, 3, 3};
  int c_in = 3;
  for (int s = 0; s < 5; ++s) {
    const int c_out = std::max(1, static_cast<int>(std::lround(base[s] * width)));
    Stage stage;
    for (int k = 0; k < depth[s]; ++k) {
      stage.convs.push_back(std::make_unique<Conv2d>(c_in, c_out, 3, Conv2dOptions::square(1, 1), rng));
      register_module("conv" + std::to_string(s + 1) + "_" + std::to_string(k + 1), *stage.convs.back());
      c_in = c_out;
    }
    stages_.push_back(std::move(stage));
    if (s == 0) {
      Tensor& w = stages_[0].convs[0]->weight.mutable_value();
      for (int64_t i = 0; i < w.numel(); ++i) w[i] = static_cast<float>(w[i] / input_std);
    }
  }
  out_channels_ = c_in;
}

Variable Vgg16::forward(const Variable& image) const {
  Variable x = image;
  for (size_t s = 0; s < stages_.size(); ++s) {
    for (const auto& conv : stages_[s].convs) x = relu(conv->forward(x));
    if (s + 1 < stages_.size()) x = max_pool2d(x, Pool2dOptions::square(2, 2, 0, /*ceil_mode=*/true));
  }
  return x;
}

}  // namespace affctx
