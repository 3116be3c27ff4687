// The region proposal network's layers: a 3x3 conv with ReLU over the backbone features, then per anchor two
// objectness logits and four box deltas. Outputs are rearranged to one row per anchor in the order
// index = (y * W + x) * A + a (position-major, anchor-minor), the layout of layers/anchors.
#pragma once

#include <memory>

#include "layers/basic_layers.h"

namespace affctx {

struct RpnOutput {
  Variable logits;  // [H*W*A, 2]  (background, object)
  Variable deltas;  // [H*W*A, 4]  (dx, dy, dw, dh)
  int height = 0, width = 0;
};

class RpnHead : public Module {
 public:
  RpnHead(int c_in, int channels, int num_anchors, Rng& rng);
  // features: [1, c_in, H, W]
  RpnOutput forward(const Variable& features) const;
  int num_anchors() const { return num_anchors_; }

 private:
  int num_anchors_;
  std::unique_ptr<Conv2d> conv_, cls_, bbox_;
};

}  // namespace affctx
