#include "layers/rpn_head.h"

#include "autograd/init.h"

namespace affctx {

RpnHead::RpnHead(int c_in, int channels, int num_anchors, Rng& rng) : num_anchors_(num_anchors) {
  conv_ = std::make_unique<Conv2d>(c_in, channels, 3, Conv2dOptions::square(1, 1), rng);
  cls_ = std::make_unique<Conv2d>(channels, 2 * num_anchors, 1, Conv2dOptions(), rng);
  bbox_ = std::make_unique<Conv2d>(channels, 4 * num_anchors, 1, Conv2dOptions(), rng);
  // py-faster-rcnn's fillers for the two predictors: N(0, 0.01) and N(0, 0.001); small deltas keep the first
  // proposals close to the anchors.
  init::normal(cls_->weight.mutable_value(), rng, 0.0, 0.01);
  init::normal(bbox_->weight.mutable_value(), rng, 0.0, 0.001);
  register_module("conv", *conv_);
  register_module("cls", *cls_);
  register_module("bbox", *bbox_);
}

RpnOutput RpnHead::forward(const Variable& features) const {
  Variable h = relu(conv_->forward(features));
  RpnOutput out;
  out.height = static_cast<int>(features.size(2));
  out.width = static_cast<int>(features.size(3));
  // [1, A*k, H, W] -> [H, W, A*k] -> [H*W*A, k]: channel a*k + j of a position is anchor a's j-th value.
  out.logits = reshape(permute(reshape(cls_->forward(h), {2 * num_anchors_, out.height, out.width}), {1, 2, 0}),
                       {-1, 2});
  out.deltas = reshape(permute(reshape(bbox_->forward(h), {4 * num_anchors_, out.height, out.width}), {1, 2, 0}),
                       {-1, 4});
  return out;
}

}  // namespace affctx
