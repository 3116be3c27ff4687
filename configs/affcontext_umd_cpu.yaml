# AffContext on the REAL UMD part-affordance dataset, on CPUs, from ImageNet VGG-16 weights (docs/design/pretrained.md: Starting from
# ImageNet weights). What to run with the real data and the authors' VGG_ILSVRC_16_layers.caffemodel (or a Keras
# or converted torchvision file): VGG-16 at width 1 with the imported conv1_1..conv5_3, conv1 and conv2 frozen as
# in the paper, no normalisation layers, and an input and heads small enough that one training iteration takes
# at most 2 s on a 2-core machine (measured with `affctx bench network`; docs/benchmarks/network.md has the numbers). The paper's
# solver (lr 0.001, momentum 0.9, weight decay 0.0005, steps of 10); the paper's variant switches (AffContext).
# Departures from the paper, all for the CPU: 256x192 inputs instead of 600 px (anchors 16-128 px, as a UMD tool
# is 25-100 px long at this size), 16 RoIs per image instead of 36, fc6/fc7 1024 wide instead of 4096 (so they
# keep their initialisation: ImageNet's 4096-wide fc6/fc7 import at fc_dim 4096 and cost about 3 s more per
# iteration here), a 56x56 mask from a 14x14 attention map with 64/32 channels instead of 244 from 30 with 512,
# the zoom for small objects (data.object_zoom 2, eval.zoom 2: four samples per frame per epoch), 3 such epochs
# with the step after 2, a 200-iteration warm-up and gradient clipping at norm 20 (safety nets the public code
# does not have).
base: base_paper.yaml
data:
  root: data/umd/part-affordance-dataset   # where the real dataset is unpacked (tools/, category_split.txt, ...)
  shorter_side: 192
  max_side: 256
  object_zoom: 2                # epochs also hold every frame zoomed 2x onto its object
  cache_dir: data/cache_umd     # the preprocessed frames, decoded once
model:
  pretrained: models/VGG_ILSVRC_16_layers.caffemodel   # or a Keras .h5, a converted torchvision .h5, or W.h5
  input_std: 1                  # ImageNet weights expect raw (mean-subtracted) 0..255 units
  backbone_width: 1.0
  backbone_pools: 4             # stride 16, as VGG-16 was trained
  norm: none
  anchor_scales: [1, 2, 4, 8]   # x the stride 16: 16, 32, 64, 128 px
  rpn_pre_nms_train: 2000
  rpn_post_nms_train: 300
  rpn_pre_nms_test: 1000
  rpn_post_nms_test: 100
  rois_per_image: 16
  fc_dim: 1024
  mask_channels: 64
  mask_fine_channels: 32
  deconv1: [4, 2, 1]            # 7 -> 14 (the attention map)
  deconv2: [4, 2, 1]            # 14 -> 28
  deconv3: [4, 2, 1]            # 28 -> 56 (the mask)
  mask_deconv: full             # as measured (docs/benchmarks/network.md); grouped, the public code's form, costs less
  attention: true
  attribute: true
  mask_loss: ce
  multi: false
solver:
  epochs: 3                     # of 4 samples per frame (plain, flipped, zoomed, both)
  lr_step_epochs: 2
  warmup_iterations: 200
  clip_grad_norm: 20
  lr_mult:                      # frozen, as in the paper: they hold the ImageNet filters
    backbone.conv1_*: 0
    backbone.conv2_*: 0
checkpoint:
  interval: 2000
log:
  interval: 50
eval:
  zoom: 2                       # a second pass on the window zoomed 2x onto the top detection
