# CPU-scale AffContext: the paper's network with narrower layers and smaller images, sized to train in minutes on 2
# cores. Departures from the paper (scale, from-scratch training, depth, zoom): an eighth of VGG-16's width,
# 320x240 inputs, a 56x56 mask, backbone stride 8 (the fourth max-pool dropped), smaller anchors (a UMD-like tool
# is 30-130 px long at 320x240), GroupNorm after the convs of the backbone and the mask branch, a higher learning
# rate with warm-up and clipping because it trains from scratch without ImageNet weights, depth as the height above
# the support plane under the object instead of per-image min-max, and a zoom: every training frame is also seen
# zoomed 2x onto its object (data.object_zoom), and evaluation runs a second pass on the window zoomed 2x onto the
# top detection (eval.zoom). README: 0.289 -> 0.466 on the novel categories from the zoom at seed 1. The variant
# switches mean the same as in the paper.
base: base_paper.yaml
data:
  shorter_side: 240
  max_side: 320
  cache_dir: data/cache         # preprocessed frames are decoded once, then read back from HDF5
  depth_mode: table             # height above the support plane, 0..160 mm -> 0..255 (base_paper: minmax)
  object_zoom: 2                # epochs also hold every frame zoomed 2x onto its object (twice the samples)
model:
  backbone_width: 0.125         # 8, 16, 32, 64, 64 channels
  backbone_pools: 3             # stride 8
  norm: group                   # GroupNorm (8 groups) after each conv: from scratch, the plain net learns too slowly
  rpn_channels: 128
  anchor_scales: [2, 4, 8, 16]  # x the stride 8: 16, 32, 64, 128 px (a UMD tool is 30-130 px long at 320x240)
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
  epochs: 3                     # of 4 samples per frame (plain, flipped, zoomed, both): 5,760 iterations
  lr_step_epochs: 2
  warmup_iterations: 200
  clip_grad_norm: 20
  lr_mult:                      # from scratch, conv1 and conv2 must learn too
    backbone.conv1_*: 1
    backbone.conv2_*: 1
checkpoint:
  interval: 1000
log:
  interval: 50
eval:
  zoom: 2                       # a second pass on the window zoomed 2x onto the top detection
