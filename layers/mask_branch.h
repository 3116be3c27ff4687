// The affordance mask branch, run on the foreground RoIs:
//   RoIAlign [F, C, 7, 7] -> 1x1 conv -> 3x3 conv -> deconv1 (bilinear init) -> attention map (30x30)
//   -> 3x3 conv x2 -> [region self-attention] -> deconv2 -> 3x3 conv x2 -> deconv3 -> mask (244x244)
//   -> 1x1 conv to 8 channels (background + 7 affordances): logits [F, 8, M, M].
// Every conv is followed by ReLU (with model.norm: group, by GroupNorm then ReLU); the deconvolutions upsample
// and are learnt from a bilinear start.
#pragma once

#include <memory>

#include "layers/affcontext_config.h"
#include "layers/basic_layers.h"
#include "layers/group_norm.h"
#include "layers/region_attention.h"

namespace affctx {

class MaskBranch : public Module {
 public:
  static constexpr int kMaskClasses = 8;
  MaskBranch(int c_in, const AffContextConfig& config, Rng& rng);
  // roi_features: [F, c_in, roi_size, roi_size] -> logits [F, 8, mask_size, mask_size]
  Variable forward(const Variable& roi_features) const;

 private:
  std::unique_ptr<Conv2d> reduce_, conv_a_, conv_b1_, conv_b2_, conv_c1_, conv_c2_, classifier_;
  std::unique_ptr<ConvTranspose2d> deconv1_, deconv2_, deconv3_;
  std::unique_ptr<RegionAttention> attention_;
  std::vector<std::unique_ptr<GroupNorm>> norms_;  // one per 3x3/1x1 conv before the classifier, or none
  // conv -> [GroupNorm] -> ReLU; `index` picks the conv's norm.
  Variable conv_relu(const Conv2d& conv, size_t index, const Variable& x) const;
};

}  // namespace affctx
