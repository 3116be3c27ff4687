# CPU-scale AffContext: the paper's network with narrower layers and smaller images, sized to train in minutes on
# 2 cores. It departs from the paper in scale only (and a higher learning rate with warm-up and clipping, because
# it trains from scratch without ImageNet weights); the switches mean the same.
base: base_paper.yaml
data:
  shorter_side: 120
  max_side: 200
model:
  backbone_width: 0.25          # 16, 32, 64, 128, 128 channels
  rpn_channels: 128
  anchor_scales: [2, 4, 8]      # 32, 64, 128 px: the objects at 160x120
  rpn_pre_nms_train: 2000
  rpn_post_nms_train: 300
  rpn_pre_nms_test: 1000
  rpn_post_nms_test: 100
  fc_dim: 256
  dropout: 0.25
  mask_channels: 64
  mask_fine_channels: 32
  deconv1: [4, 2, 1]            # 7 -> 14 (the attention map)
  deconv2: [4, 2, 1]            # 14 -> 28
  deconv3: [4, 2, 1]            # 28 -> 56 (the mask)
  score_threshold: 0.5
solver:
  lr: 0.01
  epochs: 12
  lr_step_epochs: 8
  warmup_iterations: 200
  clip_grad_norm: 20
  lr_mult:                      # from scratch, conv1 and conv2 must learn too
    backbone.conv1: 1
    backbone.conv2: 1
checkpoint:
  interval: 1000
log:
  interval: 50
