#include "layers/mask_branch.h"

namespace affctx {

MaskBranch::MaskBranch(int c_in, const AffContextConfig& config, Rng& rng) {
  const int c = config.mask_channels, f = config.mask_fine_channels;
  const auto same3 = Conv2dOptions::square(1, 1);
  using Init = ConvTranspose2d::Init;
  reduce_ = std::make_unique<Conv2d>(c_in, c, 1, Conv2dOptions(), rng);
  conv_a_ = std::make_unique<Conv2d>(c, c, 3, same3, rng);
  const DeconvSpec& d1 = config.deconv1;
  const DeconvSpec& d2 = config.deconv2;
  const DeconvSpec& d3 = config.deconv3;
  // "grouped": the public code's channel-wise upsampling (groups = output channels; one filter per channel when
  // the widths agree), else full c_in x c_out deconvolutions.
  const bool grouped = config.mask_deconv == "grouped";
  deconv1_ = std::make_unique<ConvTranspose2d>(c, c, d1.kernel, d1.stride, d1.pad, Init::kBilinear, rng, true,
                                               grouped ? c : 1);
  conv_b1_ = std::make_unique<Conv2d>(c, c, 3, same3, rng);
  conv_b2_ = std::make_unique<Conv2d>(c, c, 3, same3, rng);
  deconv2_ = std::make_unique<ConvTranspose2d>(c, f, d2.kernel, d2.stride, d2.pad, Init::kBilinear, rng, true,
                                               grouped ? f : 1);
  conv_c1_ = std::make_unique<Conv2d>(f, f, 3, same3, rng);
  conv_c2_ = std::make_unique<Conv2d>(f, f, 3, same3, rng);
  deconv3_ = std::make_unique<ConvTranspose2d>(f, f, d3.kernel, d3.stride, d3.pad, Init::kBilinear, rng, true,
                                               grouped ? f : 1);
  classifier_ = std::make_unique<Conv2d>(f, kMaskClasses, 1, Conv2dOptions(), rng);
  register_module("reduce", *reduce_);
  register_module("conv_a", *conv_a_);
  register_module("deconv1", *deconv1_);
  register_module("conv_b1", *conv_b1_);
  register_module("conv_b2", *conv_b2_);
  if (config.attention) {
    attention_ = std::make_unique<RegionAttention>(c, config.attention_alpha, rng, config.attention_softmax);
    register_module("attention", *attention_);
  }
  register_module("deconv2", *deconv2_);
  register_module("conv_c1", *conv_c1_);
  register_module("conv_c2", *conv_c2_);
  register_module("deconv3", *deconv3_);
  register_module("classifier", *classifier_);
  if (config.norm_groups_or_zero() > 0) {
    const int widths[6] = {c, c, c, c, f, f};
    const char* names[6] = {"reduce_gn", "conv_a_gn", "conv_b1_gn", "conv_b2_gn", "conv_c1_gn", "conv_c2_gn"};
    for (int i = 0; i < 6; ++i) {
      norms_.push_back(std::make_unique<GroupNorm>(widths[i], config.norm_groups));
      register_module(names[i], *norms_.back());
    }
  }
}

Variable MaskBranch::conv_relu(const Conv2d& conv, size_t index, const Variable& x) const {
  Variable y = conv.forward(x);
  if (!norms_.empty()) y = norms_[index]->forward(y);
  return relu(y);
}

Variable MaskBranch::forward(const Variable& roi_features) const {
  Variable x = conv_relu(*reduce_, 0, roi_features);
  x = conv_relu(*conv_a_, 1, x);
  x = deconv1_->forward(x);                 // [F, c, attention_size, attention_size]
  x = conv_relu(*conv_b1_, 2, x);
  x = conv_relu(*conv_b2_, 3, x);
  if (attention_) x = attention_->forward(x);
  x = deconv2_->forward(x);
  x = conv_relu(*conv_c1_, 4, x);
  x = conv_relu(*conv_c2_, 5, x);
  x = deconv3_->forward(x);                 // [F, f, mask_size, mask_size]
  return classifier_->forward(x);
}

}  // namespace affctx
