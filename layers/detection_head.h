// The detection branch: RoIAlign features [R, C, 7, 7] -> fc6 -> fc7 (ReLU, dropout) -> the classifier (objectness:
// 2 logits; a class-aware detector: background + 17 categories), box deltas (4 per class, or 4), and the affordance
// attribute head (7 independent sigmoid logits, an auxiliary task used in training only).
#pragma once

#include <memory>

#include "layers/affcontext_config.h"
#include "layers/basic_layers.h"

namespace affctx {

struct DetectionOutput {
  Variable classification;  // [R, K] logits, K = config.detection_classes(): column 0 background
  Variable deltas;          // [R, 4K] class-specific, or [R, 4]
  Variable attribute;   // [R, 7], undefined when the head is off
};

class DetectionHead : public Module {
 public:
  static constexpr int kAttributes = 7;
  DetectionHead(int c_in, const AffContextConfig& config, Rng& rng);
  DetectionOutput forward(const Variable& roi_features, Rng& rng) const;

 private:
  double dropout_;
  std::unique_ptr<Linear> fc6_, fc7_, cls_, bbox_, attribute_;
};

}  // namespace affctx
