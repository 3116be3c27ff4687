# CPU-scale AffContext: the paper's network with narrower layers and smaller images, sized to train in minutes on 2
# cores, from scratch. Every departure from base_paper.yaml (the variant switches mean the same as in the paper):
#   data:   320x240 inputs (shorter side 240, max 320; the paper: 600/1000); depth as the height above the support
#           plane under the object (depth_mode table; base_paper: per-image min-max); the zoom (object_zoom 2:
#           every training frame also zoomed 2x onto its object, four samples per frame per epoch); an HDF5 cache.
#   model:  an eighth of VGG-16's width (8..64 channels); backbone stride 8 (the fourth max-pool dropped); GroupNorm
#           after the convs of the backbone and the mask branch; anchor scales 2-16 x stride 8 = 16-128 px (a UMD-like
#           tool is 30-130 px long at 320x240; the paper: 2-32 x 16 = 32-512 px); RPN 128 channels (512); RPN top-N
#           2000/300 in training, 1000/100 at test (12000/2000, 6000/1000); fc layers 256 wide (4096) with dropout
#           0.25 (none); mask branch 64 and 32 channels (512, 512), deconvolutions [4, 2, 1] three times: 7 -> 14
#           (the attention map; the paper: 30) -> 28 -> 56 (the mask; 244), full rather than the code's channel-wise
#           (mask_deconv); score threshold 0.5 (the demo's 0.9).
#   solver: lr 0.01 (0.001) with a 200-iteration warm-up and gradient clipping at norm 20; 5 epochs of four samples
#           per frame (5 of two) with one lr step, after epoch 4 (the paper steps every 2 epochs: after 2 and 4);
#           13 minutes on the two ranks of a 2-core machine (3 epochs, the earlier default: 0.451 -> 0.625 at seed 1);
#           conv1 and conv2 train (lr_mult 1; the paper freezes them, for ImageNet weights the CPU configs lack);
#           lr_scaling none: on N ranks the rate stays 0.01 (base_paper: linear, N x lr).
#   eval:   a second pass zoomed 2x onto the top detection (eval.zoom 2). docs/history.md: 0.289 -> 0.466 on the novel
#           categories from the zoom at seed 1.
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
  mask_deconv: full             # the CPU configs' measurements were made with full deconvolutions
  score_threshold: 0.5
solver:
  lr: 0.01
  epochs: 5                     # of 4 samples per frame (plain, flipped, zoomed, both): 9,600 images
  lr_step_epochs: 4
  warmup_iterations: 200
  clip_grad_norm: 20
  lr_scaling: none              # 2 ranks keep lr 0.01 at the batch of 2: 0.457 +- 0.031 over seeds 1-4 against one
                                # rank's 0.416 +- 0.051 at 3 epochs, 0.594 +- 0.025 against 0.519 +- 0.044 at 5;
                                # linear (0.02) fell to 0.264 +- 0.038 (docs/history.md)
  lr_mult:                      # from scratch, conv1 and conv2 must learn too
    backbone.conv1_*: 1
    backbone.conv2_*: 1
checkpoint:
  interval: 1000
log:
  interval: 50
eval:
  zoom: 2                       # a second pass on the window zoomed 2x onto the top detection
