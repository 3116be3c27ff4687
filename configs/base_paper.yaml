# Paper-scale AffContext (Chu, Xu, Tang, Vela) on the UMD part-affordance dataset, novel-category split.
# Every key is listed with its value: the paper's, the public code's where the paper does not say (each such key
# says so), and from-scratch settings where ImageNet weights are absent (input_std, He initialisation); variant
# files include this one with `base:` and change the switches.
# VGG-16 at width 1 and 600 px is slow on a CPU (seconds per iteration): the *_cpu.yaml twins are the defaults.
data:
  kind: umd
  root: data/umd_synth3d/part-affordance-dataset   # the embedded synthetic dataset (affctx synth); point at real UMD
  split: category               # category | instance | novel | image
  image_test_fraction: 0.3      # only for split: image
  split_seed: 0                 # only for split: image
  depth_mode: minmax            # minmax (per image, over valid pixels) | fixed (depth_range_mm) | table (height)
  depth_range_mm: [300, 1500]
  table_max_height_mm: 160      # only for depth_mode: table (height above the support plane, 0..this -> 0..255)
  frame_size: [640, 480]        # width, height of every frame's files (the UMD Kinect frames)
  intrinsics: ~                 # [fx, fy, cx, cy] px at frame_size, for depth_mode: table; ~: Kinect 640x480 scaled
  shorter_side: 600
  max_side: 1000
  flip: true                    # horizontal flips double the training set
  object_zoom: 0                # > 1: epochs also hold every frame zoomed onto its object this much (0: none, paper)
  scale_jitter: [1.0, 1.0]      # training zoom about the object, log-uniform in [lo, hi]; [1, 1]: none (paper)
  skip_bad: false               # true: warn and skip unreadable frames instead of stopping
  cache_dir: ""                 # non-empty: cache the preprocessed dataset in HDF5 there
  prefetch: 4                   # frames decoded ahead on a background thread
model:
  detector: objectness          # objectness (the paper) | classes: background + the 17 UMD categories (AffNet)
  attention: true
  attribute: true
  mask_loss: ce                 # ce | kl (ranked)
  multi: false
  multi_ranks: 3
  attention_alpha: scalar       # scalar (paper, init 0) | per_channel (public code's scale, init 1)
  attention_softmax: paper      # paper: w_ji normalised over the summed positions i | code: the public code's, over j
  backbone_width: 1.0
  backbone_pools: 4             # VGG-16's 4 max-pools: stride 16
  norm: none                    # none (paper) | group: GroupNorm after each conv of backbone and mask branch
  norm_groups: 8
  input_std: 60                 # from scratch: the input is divided by 60 (1 for ImageNet weights, raw pixels)
  pretrained: ""                # ImageNet VGG-16 weights (.caffemodel, Keras .h5, converted torchvision, or the
                                # output of `affctx weights import`) loaded when a training starts; needs input_std: 1
  rpn_channels: 512
  anchor_scales: [2, 4, 8, 16, 32]
  anchor_ratios: [0.5, 1, 2]
  rpn_batch: 256
  rpn_fg_fraction: 0.5
  rpn_positive_iou: 0.7
  rpn_negative_iou: 0.3
  rpn_pre_nms_train: 12000
  rpn_post_nms_train: 2000
  rpn_pre_nms_test: 6000
  rpn_post_nms_test: 1000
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
  fc_dim: 4096
  dropout: 0                    # the paper does not say; the public prototxt has no dropout (py-faster-rcnn's VGG-16: 0.5)
  class_specific_bbox: true
  mask_channels: 512
  mask_fine_channels: 512
  deconv1: [8, 4, 1]            # kernel, stride, pad: 7 -> 30 (the attention map)
  deconv2: [8, 4, 1]            # 30 -> 122
  deconv3: [4, 2, 1]            # 122 -> 244 (the mask)
  mask_deconv: grouped          # the public code's channel-wise upsampling deconvolutions (256 outputs, group 256
                                # there) | full (every channel to every channel)
  mask_outside_box: background  # RoI pixels outside the gt box: background | ignore (the public code's -1)
  w_rpn_cls: 1
  w_rpn_bbox: 1
  rpn_sigma: 3
  w_cls: 3
  w_bbox: 2
  w_attribute: 1
  w_mask: 3
  test_nms: 0.3
  score_threshold: 0.9
  keep_top: 1
  max_detections: 10
  test_flip: false              # true: average the maps of the image and its mirror image (test-time flip)
solver:
  lr: 0.001
  momentum: 0.9
  weight_decay: 0.0005
  epochs: 5
  iterations: 0                 # > 0: train this many iterations (of base_batch images) instead of `epochs`
  # Data parallelism (docs/design/training.md): each iteration takes ims_per_batch images on every rank,
  # an effective batch of ranks x ims_per_batch; lr is the rate for base_batch images and lr_scaling: linear
  # multiplies it by effective batch / base_batch (Goyal et al. 2017; none: keep lr). iterations and
  # warmup_iterations count iterations of base_batch images, so the config means the same training at any rank count.
  ims_per_batch: 1              # the paper: one image per iteration
  base_batch: 1
  lr_scaling: linear
  lr_step_epochs: 2             # divide the learning rate by 10 every 2 epochs
  lr_gamma: 0.1
  warmup_iterations: 0
  clip_grad_norm: 0             # 0: off
  ema_decay: 0                  # > 0: weights.h5 is an exponential moving average of the weights (0: last iterate, the paper)
  bias_lr_mult: 2               # Caffe convention of the public code: biases learn twice as fast, no decay
  # Name rules (model/name_rules.h): a dotted-name prefix whose components may hold * and ?, the most specific
  # rule deciding; a rule that matches no parameter is an error. `affctx params --config C` prints what each touches.
  lr_mult:                      # 0 freezes: the paper and its code freeze conv1 and conv2
    backbone.conv1_*: 0         # backbone.conv1_1, conv1_2 (weight and bias)
    backbone.conv2_*: 0         # backbone.conv2_1, conv2_2
  decay_mult: {}                # over the default (1 weights, 0 biases); the public code's prototxt keeps decay on
                                # the fc biases: {detection.fc6.bias: 1, detection.fc7.bias: 1, detection.cls.bias: 1,
                                # detection.bbox.bias: 1}
seed: 1
output_dir: ""                  # empty: runs/<config file name>
checkpoint:
  interval: 2000                # iterations
  keep_last: 3
log:
  interval: 20                  # iterations between plain log lines (when not on a terminal)
eval:
  side: test
  limit: 0                      # 0: every image
  overlays: 8
  gallery: true                 # best, median and worst frame per affordance: eval/gallery.json, eval/gallery/
  zoom: 0                       # > 1: a second pass on the window zoomed this much onto the top detection (0: none)
