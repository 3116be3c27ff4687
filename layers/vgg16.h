// VGG-16 conv1_1..conv5_3 (Simonyan & Zisserman), the AffContext backbone: 13 3x3 convs with ReLU and four 2x2
// max-pools (Caffe's ceil mode), stride 16. Widths 64,128,256,512,512 times `width` (CPU configs use e.g. 0.25).
// Parameters are named conv1_1.weight ... conv5_3.bias, so under the model they read "backbone.conv3_1.weight".
#pragma once

#include <memory>
#include <vector>

#include "layers/basic_layers.h"

namespace affctx {

class Vgg16 : public Module {
 public:
  // input_std: conv1_1's He initialisation is divided by it (see AffContextConfig::input_std).
  Vgg16(double width, double input_std, Rng& rng);
  // image: [1, 3, H, W] -> features [1, out_channels(), ceil(H/16), ceil(W/16)]
  Variable forward(const Variable& image) const;
  int out_channels() const { return out_channels_; }
  static constexpr int kStride = 16;

 private:
  struct Stage {
    std::vector<std::unique_ptr<Conv2d>> convs;
  };
  std::vector<Stage> stages_;
  int out_channels_ = 0;
};

// Output size of the backbone for an input of `size` pixels along one axis (four ceil-mode 2x2 pools).
int vgg16_feature_size(int size);

}  // namespace affctx
