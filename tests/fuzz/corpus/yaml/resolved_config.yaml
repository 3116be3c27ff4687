data:
  kind: umd
  root: /work/data/umd_synth3d/part-affordance-dataset
  split: category
  image_test_fraction: 0.3
  split_seed: 0
  depth_mode: table
  depth_range_mm: [300, 1500]
  table_max_height_mm: 160
  frame_size: [640, 480]
  intrinsics: [525, 525, 319.5, 239.5]
  shorter_side: 240
  max_side: 320
  flip: true
  object_zoom: 2
  scale_jitter: [1.0, 1.0]
  skip_bad: false
  cache_dir: data/cache
  prefetch: 4
  cache_deflate: 1
model:
  detector: objectness
  attention: true
  attribute: true
  mask_loss: ce
  multi: false
  multi_ranks: 3
  attention_alpha: scalar
  attention_softmax: paper
  backbone_width: 0.125
  backbone_pools: 3
  norm: group
  norm_groups: 8
  input_std: 60
  pretrained: ""
  rpn_channels: 128
  anchor_scales: [2, 4, 8, 16]
  anchor_ratios: [0.5, 1, 2]
  rpn_batch: 256
  rpn_fg_fraction: 0.5
  rpn_positive_iou: 0.7
  rpn_negative_iou: 0.3
  rpn_pre_nms_train: 2000
  rpn_post_nms_train: 300
  rpn_pre_nms_test: 1000
  rpn_post_nms_test: 100
  rpn_nms: 0.7
  rpn_min_size: 16
  rois_per_image: 36
  roi_fg_fraction: 0.25
  roi_fg_iou: 0.5
  roi_bg_iou_hi: 0.5
  roi_bg_iou_lo: 0.0
  roi_size: 7
  roi_sampling_ratio: 2
  roi_aligned: false
  fc_dim: 256
  dropout: 0.25
  class_specific_bbox: true
  mask_channels: 64
  mask_fine_channels: 32
  deconv1: [4, 2, 1]
  deconv2: [4, 2, 1]
  deconv3: [4, 2, 1]
  mask_deconv: full
  mask_outside_box: background
  w_rpn_cls: 1
  w_rpn_bbox: 1
  rpn_sigma: 3
  w_cls: 3
  w_bbox: 2
  w_attribute: 1
  w_mask: 3
  test_nms: 0.3
  score_threshold: 0.5
  keep_top: 1
  max_detections: 10
  test_flip: false
solver:
  lr: 0.01
  momentum: 0.9
  weight_decay: 0.0005
  epochs: 5
  iterations: 0
  ims_per_batch: 1
  base_batch: 1
  lr_scaling: none
  lr_step_epochs: 4
  lr_gamma: 0.1
  warmup_iterations: 200
  clip_grad_norm: 20
  ema_decay: 0
  bias_lr_mult: 2
  lr_mult:
    backbone.conv1_*: 1
    backbone.conv2_*: 1
  decay_mult:
    {}
seed: 1
output_dir: /work/runs/affcontext_cpu
checkpoint:
  interval: 1000
  keep_last: 3
log:
  interval: 50
eval:
  side: test
  limit: 0
  overlays: 8
  zoom: 2
