#include "layers/vgg16.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace affctx {

int vgg16_feature_size(int size, int pools) {
  for (int i = 0; i < pools; ++i) size = (size + 1) / 2;
  return size;
}

Vgg16::Vgg16(double width, double input_std, int pools, int norm_groups, Rng& rng) : input_scale_(1.0 / input_std), pools_(pools) {
  if (pools < 0 || pools > 4) throw std::invalid_argument("Vgg16: pools must be in [0, 4]");
  const int base[5] = {64, 128, 256, 512, 512};
  const int depth[5] = {2, 2, 3, 3, 3};
  int c_in = 3;
  for (int s = 0; s < 5; ++s) {
    const int c_out = std::max(1, static_cast<int>(std::lround(base[s] * width)));
    Stage stage;
    for (int k = 0; k < depth[s]; ++k) {
      stage.convs.push_back(std::make_unique<Conv2d>(c_in, c_out, 3, Conv2dOptions::square(1, 1), rng));
      const std::string id = std::to_string(s + 1) + "_" + std::to_string(k + 1);
      register_module("conv" + id, *stage.convs.back());
      if (norm_groups > 0) {
        stage.norms.push_back(std::make_unique<GroupNorm>(c_out, norm_groups));
        register_module("gn" + id, *stage.norms.back());
      }
      c_in = c_out;
    }
    stages_.push_back(std::move(stage));
  }
  out_channels_ = c_in;
}

Variable Vgg16::forward(const Variable& image) const {
  // Scaling the input, rather than shrinking conv1_1's weights, keeps conv1_1's gradient in proportion to its
  // weights; tiny weights fed raw 0..255 pixels would learn thousands of times faster than the rest.
  Variable x = input_scale_ == 1.0 ? image : mul_scalar(image, input_scale_);
  for (size_t s = 0; s < stages_.size(); ++s) {
    const Stage& stage = stages_[s];
    for (size_t k = 0; k < stage.convs.size(); ++k) {
      x = stage.convs[k]->forward(x);
      if (!stage.norms.empty()) x = stage.norms[k]->forward(x);
      x = relu(x);
    }
    if (static_cast<int>(s) < pools_) x = max_pool2d(x, Pool2dOptions::square(2, 2, 0, /*ceil_mode=*/true));
  }
  return x;
}

}  // namespace affctx
