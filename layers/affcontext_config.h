// The numbers that define an AffContext network: sizes, variant switches, sampling and loss weights.
// Defaults are the paper's / the public Caffe code's (docs/design/configs.md); the CPU-scale
// configs in configs/*_cpu.yaml shrink widths and sizes. train/experiment reads these from YAML, so every field
// here has a key of the same name under `model:`.
#pragma once

#include <string>
#include <vector>

namespace affctx {

// One upsampling deconvolution of the mask branch.
struct DeconvSpec {
  int kernel = 8, stride = 4, pad = 1;
  int output_size(int input) const { return (input - 1) * stride - 2 * pad + kernel; }
};

// The object categories a class-aware detector tells apart: UMD's 17 tool categories, in the order of
// datasets::umd_categories() (alphabetical, bowl .. turner), which is also UmdSample::category_index's.
constexpr int kNumObjectCategories = 17;

struct AffContextConfig {
  // ---- variant switches (Table "Ablation Study" and the baselines) ----
  // What the detection branch classifies: "objectness" (the paper's category-agnostic AffContext: background vs
  // object, 2 logits) or "classes" (the object-aware AffordanceNet baseline, the paper's AffNet rows: background
  // plus the 17 categories, logit 0 background and logit c + 1 category c of kNumObjectCategories).
  std::string detector = "objectness";
  bool attention = true;
  bool attribute = true;
  std::string mask_loss = "ce";   // "ce" (per-pixel multinomial CE) or "kl" (ranked: KL to the rank distribution)
  bool multi = false;             // Multi baseline: the mask branch replicated once per rank
  int multi_ranks = 3;
  std::string attention_alpha = "scalar";  // "scalar" (paper: one learnt alpha, init 0) or "per_channel" (code: init 1)
  // "paper" (w_ji normalised over the summed positions i) or "code" (the public code's: over j; region_attention.h)
  std::string attention_softmax = "paper";

  // ---- backbone: VGG-16 conv1_1..conv5_3, stride 16 ----
  double backbone_width = 1.0;    // multiplies 64,128,256,512,512
  // Typical magnitude of the mean-subtracted input (raw 0..255 units, as in the Caffe code). The backbone divides
  // its input by it, so that from-scratch He-initialised layers see O(1) activations; 1 keeps raw pixel units (as
  // ImageNet-trained VGG weights expect).
  double input_std = 1.0;
  int backbone_pools = 4;         // 4: stride 16 (paper); 3: stride 8 (CPU-scale configs, see Vgg16)
  // Normalisation after each conv of the backbone and the mask branch: "none" (the paper) or "group" (GroupNorm,
  // a departure that the from-scratch CPU configs use, see layers/group_norm.h).
  std::string norm = "none";
  int norm_groups = 8;
  int norm_groups_or_zero() const { return norm == "group" ? norm_groups : 0; }

  // ---- RPN ----
  int rpn_channels = 512;
  std::vector<double> anchor_scales{2, 4, 8, 16, 32};
  std::vector<double> anchor_ratios{0.5, 1, 2};
  int feat_stride() const { return 1 << backbone_pools; }  // also the anchors' base size
  int rpn_batch = 256;
  double rpn_fg_fraction = 0.5;
  double rpn_positive_iou = 0.7;
  double rpn_negative_iou = 0.3;
  int rpn_pre_nms_train = 12000, rpn_post_nms_train = 2000;
  int rpn_pre_nms_test = 6000, rpn_post_nms_test = 1000;
  double rpn_nms = 0.7;
  double rpn_min_size = 16;

  // ---- RoI sampling ----
  int rois_per_image = 36;
  double roi_fg_fraction = 0.25;
  double roi_fg_iou = 0.5;
  double roi_bg_iou_hi = 0.5, roi_bg_iou_lo = 0.0;

  // ---- detection head ----
  int roi_size = 7;               // RoIAlign output of both branches
  int roi_sampling_ratio = 2;
  bool roi_aligned = false;       // half-pixel offset (Detectron2 aligned=True); the Caffe code has none
  int fc_dim = 4096;
  double dropout = 0.5;
  // detection_classes() x 4 deltas (8 for objectness, as in the public code; 72 for classes), or 4 for all.
  bool class_specific_bbox = true;

  // ---- mask branch ----
  int mask_channels = 512;        // convs before and at the attention map
  int mask_fine_channels = 512;   // convs after the second deconv
  DeconvSpec deconv1{8, 4, 1};    // roi_size -> attention map (7 -> 30)
  DeconvSpec deconv2{8, 4, 1};    // attention map -> 122
  DeconvSpec deconv3{4, 2, 1};    // 122 -> mask (244)
  // "full" (every input channel to every output) or "grouped" (the public code's: groups = output channels, so a
  // channel-wise upsampler when the widths agree; needs mask_channels divisible by mask_fine_channels).
  std::string mask_deconv = "full";
  // RoI pixels outside the object's gt box: trained as "background" (ours) or "ignore"d (the public code's -1).
  std::string mask_outside_box = "background";
  int attention_size() const { return deconv1.output_size(roi_size); }
  int mask_size() const { return deconv3.output_size(deconv2.output_size(attention_size())); }

  // ---- loss weights (public code) ----
  double w_rpn_cls = 1, w_rpn_bbox = 1, rpn_sigma = 3;
  double w_cls = 3, w_bbox = 2, w_attribute = 1, w_mask = 3;

  // ---- inference ----
  double test_nms = 0.3;
  double score_threshold = 0.9;
  int keep_top = 1;               // at least this many detections are kept even below the threshold
  int max_detections = 10;
  bool test_flip = false;         // average the maps of the image and of its mirror image (not in the paper)

  bool class_aware() const { return detector == "classes"; }
  // Logits of the detection branch's classifier: 2 (background, object) or 1 + kNumObjectCategories.
  int detection_classes() const { return class_aware() ? 1 + kNumObjectCategories : 2; }
  int box_deltas() const { return class_specific_bbox ? 4 * detection_classes() : 4; }

  // The paper's name of this variant: "Obj-wise", "Obj-wise+attribute", "Obj-wise+attention", "AffContext",
  // "KLdiv", "AffContext_KL-att", "Multi" (or a descriptive combination for other switch settings); with classes,
  // "AffNet" for the Obj-wise switches, else the Obj-wise name's AffNet form or "<name>+classes".
  std::string variant_name() const;
  // Whether the outputs are read as a ranking (the ranked table applies).
  bool ranked() const { return mask_loss == "kl" || multi; }

  // Throws std::invalid_argument naming the first inconsistent field: a setting outside its range or choices
  // (visit_settings), then the settings that must agree with each other.
  void validate() const;

  // Every setting under its config key (without the "model." prefix) with its range or choices: the one place they
  // are stated. The defaults are the members' initialisers above. The config reader and validate() both walk it.
  // A visitor has number(key, T&, lo, hi) for int and double (inclusive bounds), choice(key, std::string&,
  // choices), flag(key, bool&), list(key, std::vector<double>&) and deconv(key, DeconvSpec&).
  template <class Visitor, class Self>
  static void visit_settings(Self& m, Visitor& v);
};

template <class Visitor, class Self>
void AffContextConfig::visit_settings(Self& m, Visitor& v) {
  constexpr double kHuge = 1e300;
  v.choice("detector", m.detector, {"objectness", "classes"});
  v.flag("attention", m.attention);
  v.flag("attribute", m.attribute);
  v.choice("mask_loss", m.mask_loss, {"ce", "kl"});
  v.flag("multi", m.multi);
  v.number("multi_ranks", m.multi_ranks, 1, 9);
  v.choice("attention_alpha", m.attention_alpha, {"scalar", "per_channel"});
  v.choice("attention_softmax", m.attention_softmax, {"paper", "code"});
  v.number("backbone_width", m.backbone_width, 0.01, 4.0);
  v.number("input_std", m.input_std, 1e-6, 1e6);
  v.choice("norm", m.norm, {"none", "group"});
  v.number("norm_groups", m.norm_groups, 1, 1024);
  v.number("backbone_pools", m.backbone_pools, 1, 4);
  v.number("rpn_channels", m.rpn_channels, 1, 8192);
  v.list("anchor_scales", m.anchor_scales);
  v.list("anchor_ratios", m.anchor_ratios);
  v.number("rpn_batch", m.rpn_batch, 1, 100000);
  v.number("rpn_fg_fraction", m.rpn_fg_fraction, 0.0, 1.0);
  v.number("rpn_positive_iou", m.rpn_positive_iou, 0.0, 1.0);
  v.number("rpn_negative_iou", m.rpn_negative_iou, 0.0, 1.0);
  v.number("rpn_pre_nms_train", m.rpn_pre_nms_train, 1, 1000000);
  v.number("rpn_post_nms_train", m.rpn_post_nms_train, 1, 1000000);
  v.number("rpn_pre_nms_test", m.rpn_pre_nms_test, 1, 1000000);
  v.number("rpn_post_nms_test", m.rpn_post_nms_test, 1, 1000000);
  v.number("rpn_nms", m.rpn_nms, 0.0, 1.0);
  v.number("rpn_min_size", m.rpn_min_size, 0.0, 10000.0);
  v.number("rois_per_image", m.rois_per_image, 1, 10000);
  v.number("roi_fg_fraction", m.roi_fg_fraction, 0.001, 1.0);  // some foreground, or nothing to learn masks from
  v.number("roi_fg_iou", m.roi_fg_iou, 0.0, 1.0);
  v.number("roi_bg_iou_hi", m.roi_bg_iou_hi, 0.0, 1.0);
  v.number("roi_bg_iou_lo", m.roi_bg_iou_lo, 0.0, 1.0);
  v.number("roi_size", m.roi_size, 1, 64);
  v.number("roi_sampling_ratio", m.roi_sampling_ratio, 0, 16);
  v.flag("roi_aligned", m.roi_aligned);
  v.number("fc_dim", m.fc_dim, 1, 65536);
  v.number("dropout", m.dropout, 0.0, 0.99);
  v.flag("class_specific_bbox", m.class_specific_bbox);
  v.number("mask_channels", m.mask_channels, 8, 8192);
  v.number("mask_fine_channels", m.mask_fine_channels, 1, 8192);
  v.deconv("deconv1", m.deconv1);
  v.deconv("deconv2", m.deconv2);
  v.deconv("deconv3", m.deconv3);
  v.choice("mask_deconv", m.mask_deconv, {"full", "grouped"});
  v.choice("mask_outside_box", m.mask_outside_box, {"background", "ignore"});
  v.number("w_rpn_cls", m.w_rpn_cls, 0.0, kHuge);
  v.number("w_rpn_bbox", m.w_rpn_bbox, 0.0, kHuge);
  v.number("rpn_sigma", m.rpn_sigma, 1e-6, kHuge);
  v.number("w_cls", m.w_cls, 0.0, kHuge);
  v.number("w_bbox", m.w_bbox, 0.0, kHuge);
  v.number("w_attribute", m.w_attribute, 0.0, kHuge);
  v.number("w_mask", m.w_mask, 0.0, kHuge);
  v.number("test_nms", m.test_nms, 0.0, 1.0);
  v.number("score_threshold", m.score_threshold, 0.0, 1.0);
  v.number("keep_top", m.keep_top, 0, 1000);
  v.number("max_detections", m.max_detections, 1, 1000);
  v.flag("test_flip", m.test_flip);
}

}  // namespace affctx
