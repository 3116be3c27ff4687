// The smallest AffContext the inference tests run (width 1/8 VGG, 16-wide RPN, 32-wide heads, 16/8 mask
// channels), keeping every detection an untrained model makes (score threshold 0, at most 4).
#pragma once

#include "layers/affcontext.h"

namespace affctx::testing {

inline AffContextConfig small_affcontext_config(bool test_flip = false) {
  AffContextConfig c;
  c.backbone_width = 0.125;
  c.input_std = 60;
  c.rpn_channels = 16;
  c.anchor_scales = {2, 4};
  c.rpn_pre_nms_test = 100, c.rpn_post_nms_test = 20;
  c.fc_dim = 32;
  c.mask_channels = 16;
  c.mask_fine_channels = 8;
  c.deconv1 = {4, 2, 1}, c.deconv2 = {4, 2, 1}, c.deconv3 = {4, 2, 1};
  c.score_threshold = 0.0;
  c.max_detections = 4;
  c.test_flip = test_flip;
  return c;
}

}  // namespace affctx::testing
