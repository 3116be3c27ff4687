#include "layers/detection_head.h"

namespace affctx {

DetectionHead::DetectionHead(int c_in, const AffContextConfig& config, Rng& rng) : dropout_(config.dropout) {
  const int flat = c_in * config.roi_size * config.roi_size;
  fc6_ = std::make_unique<Linear>(flat, config.fc_dim, rng);
  fc7_ = std::make_unique<Linear>(config.fc_dim, config.fc_dim, rng);
  // py-faster-rcnn fillers: cls N(0, 0.01), bbox N(0, 0.001).
  cls_ = std::make_unique<Linear>(config.fc_dim, config.detection_classes(), rng, 0.01);
  bbox_ = std::make_unique<Linear>(config.fc_dim, config.box_deltas(), rng, 0.001);
  register_module("fc6", *fc6_);
  register_module("fc7", *fc7_);
  register_module("cls", *cls_);
  register_module("bbox", *bbox_);
  if (config.attribute) {
    attribute_ = std::make_unique<Linear>(config.fc_dim, kAttributes, rng, 0.01);
    register_module("attribute", *attribute_);
  }
}

DetectionOutput DetectionHead::forward(const Variable& roi_features, Rng& rng) const {
  Variable x = reshape(roi_features, {roi_features.size(0), -1});
  x = dropout(relu(fc6_->forward(x)), dropout_, training(), rng);
  x = dropout(relu(fc7_->forward(x)), dropout_, training(), rng);
  DetectionOutput out;
  out.classification = cls_->forward(x);
  out.deltas = bbox_->forward(x);
  if (attribute_) out.attribute = attribute_->forward(x);
  return out;
}

}  // namespace affctx
