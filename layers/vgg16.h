// VGG-16 conv1_1..conv5_3 (Simonyan & Zisserman), the AffContext backbone: 13 3x3 convs with ReLU and four 2x2
// max-pools (Caffe's ceil mode), stride 16. Widths 64,128,256,512,512 times `width` (CPU configs use e.g. 0.25).
// `pools` < 4 drops the last pools (3: stride 8), a CPU-scale departure from the paper that keeps small inputs'
// objects several feature cells wide.
// Parameters are named conv1_1.weight ... conv5_3.bias, so under the model they read "backbone.conv3_1.weight".
#pragma once

#include <memory>
#include <vector>

#include "layers/basic_layers.h"
#include "layers/group_norm.h"

namespace affctx {

class Vgg16 : public Module {
 public:
  // input_std: the input is divided by it before conv1_1 (see AffContextConfig::input_std); norm_groups > 0
  // puts a GroupNorm with that many groups between each conv and its ReLU.
  Vgg16(double width, double input_std, int pools, int norm_groups, Rng& rng);
  // image: [1, 3, H, W] -> features [1, out_channels(), ceil(H/stride()), ceil(W/stride())]
  Variable forward(const Variable& image) const;
  int out_channels() const { return out_channels_; }
  int stride() const { return 1 << pools_; }

 private:
  struct Stage {
    std::vector<std::unique_ptr<Conv2d>> convs;
    std::vector<std::unique_ptr<GroupNorm>> norms;  // empty without normalisation
  };
  std::vector<Stage> stages_;
  int out_channels_ = 0;
  double input_scale_ = 1.0;
  int pools_ = 4;
};

// Output size of the backbone for an input of `size` pixels along one axis (`pools` ceil-mode 2x2 pools).
int vgg16_feature_size(int size, int pools = 4);

}  // namespace affctx
