// The detection branch: RoIAlign features [R, C, 7, 7] -> fc6 -> fc7 (ReLU, dropout) -> objectness (2 logits),
// box deltas (8 class-specific or 4), and the affordance attribute head (7 independent sigmoid logits, an
// auxiliary task used in training only).
#pragma once

#include <memory>

#include "layers/affcontext_config.h"
#include "layers/basic_layers.h"

namespace affctx {

struct DetectionOutput {
  Variable objectness;  // [R, 2]
  Variable deltas;      // [R, 8] or [R, 4]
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
