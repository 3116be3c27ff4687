#include "layers/affcontext.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "autograd/flops.h"
#include "layers/anchor_targets.h"
#include "layers/anchors.h"
#include "layers/mask_targets.h"
#include "layers/nms.h"
#include "layers/proposal_targets.h"
#include "layers/proposals.h"
#include "layers/roi_align.h"

namespace affctx {
namespace {

AnchorOptions anchor_options(const AffContextConfig& c) {
  AnchorOptions o;
  o.base_size = c.feat_stride();
  o.ratios.assign(c.anchor_ratios.begin(), c.anchor_ratios.end());
  o.scales.assign(c.anchor_scales.begin(), c.anchor_scales.end());
  return o;
}

RoIAlignOptions roi_options(const AffContextConfig& c) {
  RoIAlignOptions o;
  o.pooled_height = o.pooled_width = c.roi_size;
  o.spatial_scale = 1.0f / static_cast<float>(c.feat_stride());
  o.sampling_ratio = c.roi_sampling_ratio;
  o.aligned = c.roi_aligned;
  return o;
}

// Label map of the pixels whose affordance has rank `rank` (Multi's per-rank targets); 255 stays ignore.
cv::Mat rank_label_map(const std::vector<cv::Mat>& ranks, int rank) {
  cv::Mat out = cv::Mat::zeros(ranks.at(0).size(), CV_8UC1);
  for (int a = 0; a < kNumAffordances; ++a) {
    const cv::Mat& r = ranks.at(a);
    for (int y = 0; y < out.rows; ++y) {
      const uint8_t* src = r.ptr<uint8_t>(y);
      uint8_t* dst = out.ptr<uint8_t>(y);
      for (int x = 0; x < out.cols; ++x) {
        if (src[x] == 255) dst[x] = 255;
        else if (src[x] == rank && dst[x] == 0) dst[x] = static_cast<uint8_t>(a + 1);
      }
    }
  }
  return out;
}

// Probabilities of column 1 of a [N, 2] logit matrix.
std::vector<float> object_probabilities(const Tensor& logits) {
  const int64_t n = logits.size(0);
  std::vector<float> p(n);
  for (int64_t i = 0; i < n; ++i) {
    const float a = logits[2 * i], b = logits[2 * i + 1];
    p[i] = 1.0f / (1.0f + std::exp(a - b));
  }
  return p;
}

// Charges the wall time and FLOPs between two restarts to one part of a ForwardProfile; a null part charges
// nothing, so an unprofiled forward pays only the clock reads.
class PartTimer {
 public:
  explicit PartTimer(PartCost* part) { start(part); }
  ~PartTimer() { stop(); }
  PartTimer(const PartTimer&) = delete;
  PartTimer& operator=(const PartTimer&) = delete;

  void restart(PartCost* part) {
    stop();
    start(part);
  }

 private:
  using Clock = std::chrono::steady_clock;
  void start(PartCost* part) {
    part_ = part;
    if (!part_) return;
    flops_.emplace();
    start_ = Clock::now();
  }
  void stop() {
    if (!part_) return;
    part_->seconds += std::chrono::duration<double>(Clock::now() - start_).count();
    part_->flops += flops_->total();
    flops_.reset();
    part_ = nullptr;
  }

  PartCost* part_ = nullptr;
  std::optional<FlopScope> flops_;
  Clock::time_point start_;
};

// What f computes, charged to one part of the profile (nothing without a profile).
template <class F>
auto timed(ForwardProfile* profile, PartCost ForwardProfile::*part, F&& f) {
  PartTimer timer(profile ? &(profile->*part) : nullptr);
  return f();
}

// ---- forward_train's stages ----

// L_rpn: the anchors' targets for the ground-truth box (sampled from rng), the RPN's classification and box losses.
void add_rpn_losses(const AffContextConfig& c, const RpnOutput& rpn, const std::vector<Box>& anchors,
                    const std::vector<Box>& gt_boxes, int height, int width, Rng& rng, ForwardProfile* profile,
                    LossTerms& out) {
  const AnchorTargets targets = timed(profile, &ForwardProfile::targets, [&] {
    AnchorTargetOptions at;
    at.positive_iou = static_cast<float>(c.rpn_positive_iou);
    at.negative_iou = static_cast<float>(c.rpn_negative_iou);
    at.batch_size = c.rpn_batch;
    at.fg_fraction = static_cast<float>(c.rpn_fg_fraction);
    return compute_anchor_targets(anchors, gt_boxes, height, width, at, rng);
  });
  PartTimer timer(profile ? &profile->losses : nullptr);
  out.add("rpn_cls", softmax_cross_entropy(rpn.logits, targets.labels, -1), c.w_rpn_cls);
  out.add("rpn_bbox",
          smooth_l1(rpn.deltas, targets.bbox_targets, c.rpn_sigma, targets.inside_weights, targets.outside_weights,
                    1.0),
          c.w_rpn_bbox);
}

// The second stage's input, constants for it: the RPN's proposals and the RoIs sampled among them (from rng),
// labelled with the object's class for a class-aware detector.
ProposalTargets sample_second_stage(const AffContextConfig& c, const RpnOutput& rpn, const std::vector<Box>& anchors,
                                    const GroundTruth& gt, const std::vector<Box>& gt_boxes, int height, int width,
                                    float image_scale, Rng& rng) {
  NoGradGuard no_grad;
  ProposalOptions po{c.rpn_pre_nms_train, c.rpn_post_nms_train, static_cast<float>(c.rpn_nms),
                     static_cast<float>(c.rpn_min_size)};
  const Proposals proposals = generate_proposals(Tensor::from_data({rpn.logits.size(0)},
                                                                   object_probabilities(rpn.logits.value()).data(),
                                                                   rpn.logits.size(0)),
                                                 rpn.deltas.value(), anchors, height, width, image_scale, po);
  ProposalTargetOptions pt;
  pt.rois_per_image = c.rois_per_image;
  pt.fg_fraction = static_cast<float>(c.roi_fg_fraction);
  pt.fg_iou = static_cast<float>(c.roi_fg_iou);
  pt.bg_iou_hi = static_cast<float>(c.roi_bg_iou_hi);
  pt.bg_iou_lo = static_cast<float>(c.roi_bg_iou_lo);
  ProposalTargets rois = sample_rois(proposals.boxes, gt_boxes, pt, rng);
  if (c.class_aware()) assign_roi_classes(rois, {gt.category}, c.detection_classes());
  return rois;
}

// L_det: the RoIs' classification and their class-specific (or agnostic) box regression.
void add_detection_losses(const AffContextConfig& c, const DetectionOutput& det, const ProposalTargets& rois,
                          ForwardProfile* profile, LossTerms& out) {
  PartTimer timer(profile ? &profile->losses : nullptr);
  const int num_rois = static_cast<int>(rois.rois.size());
  out.add("cls", softmax_cross_entropy(det.classification, rois.labels, -1), c.w_cls);
  if (c.class_specific_bbox) {
    out.add("bbox", smooth_l1(det.deltas, rois.bbox_targets, 1.0, rois.bbox_inside_weights, rois.bbox_outside_weights,
                              num_rois), c.w_bbox);
  } else {
    out.add("bbox", smooth_l1(det.deltas, rois.bbox_targets_agnostic, 1.0, rois.bbox_inside_weights_agnostic,
                              rois.bbox_outside_weights_agnostic, num_rois), c.w_bbox);
  }
}

// The auxiliary attribute task: lambda2 / N sum_i BCE(attribute_i) over the foreground RoIs, each RoI's target
// the object's affordances.
void add_attribute_loss(const AffContextConfig& c, const DetectionOutput& det, const ProposalTargets& rois,
                        const GroundTruth& gt, ForwardProfile* profile, LossTerms& out) {
  PartTimer timer(profile ? &profile->losses : nullptr);
  Tensor targets({rois.num_fg, kNumAffordances});
  for (int i = 0; i < rois.num_fg; ++i)
    for (int a = 0; a < kNumAffordances; ++a) targets[i * kNumAffordances + a] = gt.attributes[a];
  out.add("attribute",
          bce_with_logits(slice(det.attribute, 0, 0, rois.num_fg), targets, Tensor(),
                          static_cast<double>(rois.num_fg) * kNumAffordances),
          c.w_attribute);
}

// L_aff: each mask branch on the foreground RoIs against its targets (the label map; Multi: the label map of its
// rank; KL: the ranks' distribution), summed over the branches.
void add_mask_losses(const AffContextConfig& c, const std::vector<std::unique_ptr<MaskBranch>>& masks,
                     const Variable& features, const ProposalTargets& rois, const GroundTruth& gt,
                     ForwardProfile* profile, LossTerms& out) {
  const std::vector<Box> fg_rois(rois.rois.begin(), rois.rois.begin() + rois.num_fg);
  const std::vector<Box> fg_objects(rois.num_fg, gt.box);
  const Variable mask_features =
      timed(profile, &ForwardProfile::mask, [&] { return roi_align(features, fg_rois, roi_options(c)); });
  const int m = c.mask_size();
  const bool ignore_outside = c.mask_outside_box == "ignore";
  Variable mask_loss;
  for (size_t r = 0; r < masks.size(); ++r) {
    const Variable logits = timed(profile, &ForwardProfile::mask, [&] { return masks[r]->forward(mask_features); });
    Variable loss;
    if (c.mask_loss == "kl") {
      const Tensor target = timed(profile, &ForwardProfile::targets, [&] {
        return compute_ranked_mask_targets(gt.ranks, fg_rois, fg_objects, m, ignore_outside);
      });
      loss = timed(profile, &ForwardProfile::losses, [&] { return kl_div(logits, target, 1); });
    } else {
      const std::vector<int> labels = timed(profile, &ForwardProfile::targets, [&] {
        const cv::Mat& target_map = c.multi ? rank_label_map(gt.ranks, static_cast<int>(r) + 1) : gt.label;
        return compute_mask_labels(target_map, fg_rois, fg_objects, m, ignore_outside);
      });
      loss = timed(profile, &ForwardProfile::losses, [&] { return softmax_cross_entropy(logits, labels, -1); });
    }
    mask_loss = mask_loss.defined() ? add(mask_loss, loss) : loss;
  }
  PartTimer timer(profile ? &profile->losses : nullptr);
  out.add("mask", mask_loss, c.w_mask);
}

}  // namespace

LossTerms::LossTerms(const std::vector<std::string>& names) {
  for (const std::string& name : names) terms.emplace_back(name, Variable());
}

void LossTerms::add(const std::string& name, const Variable& value, double weight) {
  for (auto& [term, variable] : terms)
    if (term == name) {
      if (variable.defined()) throw std::logic_error("LossTerms: term '" + name + "' added twice");
      variable = mul_scalar(value, weight);
      total = total.defined() ? affctx::add(total, variable) : variable;
      return;
    }
  throw std::logic_error("LossTerms: the model has no loss term '" + name + "'");
}

double LossTerms::value(const std::string& name) const {
  for (const auto& [term, variable] : terms)
    if (term == name) return variable.defined() ? variable.item() : 0.0;
  throw std::out_of_range("LossTerms: no loss term '" + name + "'");
}

AffContext::AffContext(const AffContextConfig& config, Rng& rng) : config_(config) {
  config_.validate();
  base_anchors_ = generate_anchors(anchor_options(config_));
  backbone_ = std::make_unique<Vgg16>(config_.backbone_width, config_.input_std, config_.backbone_pools,
                                      config_.norm_groups_or_zero(), rng);
  const int c = backbone_->out_channels();
  rpn_ = std::make_unique<RpnHead>(c, config_.rpn_channels, static_cast<int>(base_anchors_.size()), rng);
  detection_ = std::make_unique<DetectionHead>(c, config_, rng);
  register_module("backbone", *backbone_);
  register_module("rpn", *rpn_);
  register_module("detection", *detection_);
  const int branches = config_.multi ? config_.multi_ranks : 1;
  for (int r = 0; r < branches; ++r) {
    masks_.push_back(std::make_unique<MaskBranch>(c, config_, rng));
    register_module(branches == 1 ? "mask" : "mask_rank" + std::to_string(r + 1), *masks_.back());
  }
}

std::vector<std::string> AffContext::loss_term_names() const {
  std::vector<std::string> names{"rpn_cls", "rpn_bbox", "cls", "bbox"};
  if (config_.attribute) names.push_back("attribute");
  names.push_back("mask");
  return names;
}

LossTerms AffContext::forward_train(const Tensor& image, float image_scale, const GroundTruth& gt, Rng& rng,
                                     ForwardProfile* profile) const {
  check_shape(image.dim() == 4 && image.size(0) == 1 && image.size(1) == 3, "AffContext::forward_train",
              "image must be [1, 3, H, W], got " + shape_str(image.shape()));
  const AffContextConfig& c = config_;
  if (c.class_aware() && (gt.category < 0 || gt.category >= kNumObjectCategories))
    throw std::invalid_argument("AffContext::forward_train: model.detector: classes needs the object's category in "
                                "[0, " + std::to_string(kNumObjectCategories) + "), got " +
                                std::to_string(gt.category));
  if (profile) *profile = ForwardProfile{};
  const int height = static_cast<int>(image.size(2)), width = static_cast<int>(image.size(3));
  const std::vector<Box> gt_boxes{gt.box};
  LossTerms out(loss_term_names());

  // The stages, in the order they draw from `rng`: anchor sampling, RoI sampling, the detection head's dropout.
  const Variable features = timed(profile, &ForwardProfile::backbone, [&] { return backbone_->forward(Variable(image)); });
  const RpnOutput rpn = timed(profile, &ForwardProfile::rpn, [&] { return rpn_->forward(features); });
  const std::vector<Box> anchors = timed(profile, &ForwardProfile::targets, [&] {
    return shift_anchors(base_anchors_, rpn.height, rpn.width, c.feat_stride());
  });
  add_rpn_losses(c, rpn, anchors, gt_boxes, height, width, rng, profile, out);
  const ProposalTargets rois = timed(profile, &ForwardProfile::targets, [&] {
    return sample_second_stage(c, rpn, anchors, gt, gt_boxes, height, width, image_scale, rng);
  });
  if (profile) {
    profile->detection_rois = static_cast<int>(rois.rois.size());
    profile->mask_rois = rois.num_fg;
  }
  const DetectionOutput det = timed(profile, &ForwardProfile::detection, [&] {
    return detection_->forward(roi_align(features, rois.rois, roi_options(c)), rng);
  });
  add_detection_losses(c, det, rois, profile, out);
  if (rois.num_fg == 0) return out;  // nothing to learn masks or attributes from (only possible without a gt box)
  if (det.attribute.defined()) add_attribute_loss(c, det, rois, gt, profile, out);
  add_mask_losses(c, masks_, features, rois, gt, profile, out);
  return out;
}

namespace {

// [1, C, H, W] mirrored left-right, one plane at a time (views of the tensors' storage).
Tensor mirror_image(const Tensor& image) {
  Tensor out(image.shape());
  const int h = static_cast<int>(image.size(2)), w = static_cast<int>(image.size(3));
  for (int64_t p = 0; p < image.size(0) * image.size(1); ++p) {
    const cv::Mat src(h, w, CV_32F, const_cast<float*>(image.data()) + p * h * w);
    cv::Mat dst(h, w, CV_32F, out.data() + p * h * w);
    cv::flip(src, dst, 1);
  }
  return out;
}

// Each RoI's detection score and class: for a class-aware detector its best non-background class and that
// class's probability, else class 1 (object) and the objectness.
struct RoiScores {
  std::vector<float> scores;
  std::vector<int> classes;
};

RoiScores score_rois(const AffContextConfig& c, const DetectionOutput& det) {
  RoiScores out;
  std::vector<float>& scores = out.scores;
  std::vector<int>& classes = out.classes;
  if (c.class_aware()) {
    const Tensor probabilities = softmax(det.classification, 1).value();  // [N, K]
    const int64_t k_classes = probabilities.size(1);
    for (int64_t i = 0; i < probabilities.size(0); ++i) {
      const float* p = probabilities.data() + i * k_classes;
      const int best = static_cast<int>(std::max_element(p + 1, p + k_classes) - p);
      classes.push_back(best);
      scores.push_back(p[best]);
    }
  } else {
    scores = object_probabilities(det.classification.value());
    classes.assign(scores.size(), 1);
  }
  return out;
}

// Each RoI's detected box: its proposal moved by the regression deltas ([N, 4] or [N, 4K]), clipped to the
// height x width image.
std::vector<Box> decode_detection_boxes(const AffContextConfig& c, const Tensor& deltas, const std::vector<Box>& rois,
                                        const std::vector<int>& classes, int height, int width) {
  const int64_t stride = deltas.size(1);
  const BoxNormalization norm;
  std::vector<Box> boxes(rois.size());
  for (size_t i = 0; i < boxes.size(); ++i) {
    // Class-specific deltas: the RoI's class's four columns (the object's, 4..7, for objectness).
    const int64_t column = c.class_specific_bbox ? 4 * static_cast<int64_t>(classes[i]) : 0;
    BoxDelta d{};
    for (int k = 0; k < 4; ++k) d[k] = deltas[static_cast<int64_t>(i) * stride + column + k];
    boxes[i] = clip_box(decode_box(rois[i], norm.denormalize(d)), height, width);
  }
  return boxes;
}

// The detections kept: NMS, then those scoring at least the threshold, or among the keep_top best.
std::vector<int> choose_detections(const AffContextConfig& c, const std::vector<Box>& boxes,
                                   const std::vector<float>& scores) {
  // One class-agnostic NMS over every RoI's score, for both detectors: a UMD frame shows one object, and two
  // boxes of different classes on one object would paste its masks twice and let the zoom pass pick either.
  std::vector<int> keep = nms(boxes, scores, static_cast<float>(c.test_nms), c.max_detections);
  std::vector<int> chosen;
  for (size_t k = 0; k < keep.size(); ++k)
    if (scores[keep[k]] >= c.score_threshold || static_cast<int>(k) < c.keep_top) chosen.push_back(keep[k]);
  return chosen;
}

// Where a detection's M x M maps go in the output maps: its box in output pixels, the whole-pixel size its maps
// are resized to, and the part of that inside the maps (empty: nothing to paste).
struct PasteBox {
  Box box;
  cv::Size size;
  cv::Rect roi;
};

PasteBox paste_box(const Box& image_box, float image_scale, int out_h, int out_w) {
  Box b = image_box;
  for (float& v : b) v /= image_scale;
  b = clip_box(b, out_h, out_w);
  const int x1 = static_cast<int>(std::floor(b[0])), y1 = static_cast<int>(std::floor(b[1]));
  const int x2 = static_cast<int>(std::ceil(b[2])), y2 = static_cast<int>(std::ceil(b[3]));
  const int bw = std::max(1, x2 - x1 + 1), bh = std::max(1, y2 - y1 + 1);
  return {b, cv::Size(bw, bh), cv::Rect(x1, y1, std::min(bw, out_w - x1), std::min(bh, out_h - y1))};
}

// Channel `channel` of detection `d` of maps: [D, C, M, M], bilinearly resized to the box, cropped to its roi.
cv::Mat resized_to_box(const Tensor& maps, int64_t d, int channel, const PasteBox& paste) {
  const int channels = static_cast<int>(maps.size(1)), m = static_cast<int>(maps.size(2));
  const cv::Mat map(m, m, CV_32FC1, const_cast<float*>(maps.data() + (d * channels + channel) * m * m));
  cv::Mat resized;
  cv::resize(map, resized, paste.size, 0, 0, cv::INTER_LINEAR);
  return resized(cv::Rect(0, 0, paste.roi.width, paste.roi.height));
}

// probs: [D, 8, M, M], detection d's into its box: the background by min, each affordance by max.
void paste_mask_maps(const Tensor& probs, int64_t d, const PasteBox& paste, cv::Mat& background,
                     std::vector<cv::Mat>& probability) {
  for (int k = 0; k < MaskBranch::kMaskClasses; ++k) {
    const cv::Mat pasted = resized_to_box(probs, d, k, paste);
    if (k == 0) {
      cv::Mat target = background(paste.roi);
      cv::min(target, pasted, target);
    } else {
      cv::Mat target = probability[k - 1](paste.roi);
      cv::max(target, pasted, target);
    }
  }
}

// Multi's ranked: [D, 7, M, M], detection d's into its box, each affordance by max.
void paste_ranked_maps(const Tensor& ranked, int64_t d, const PasteBox& paste, std::vector<cv::Mat>& ranked_maps) {
  for (int a = 0; a < kNumAffordances; ++a) {
    cv::Mat target = ranked_maps[a](paste.roi);
    cv::max(target, resized_to_box(ranked, d, a, paste), target);
  }
}

}  // namespace

Tensor combine_rank_probabilities(const std::vector<Tensor>& probs) {
  if (probs.empty()) throw std::invalid_argument("combine_rank_probabilities: no branches");
  const Tensor& first = probs.front();
  check_shape(first.dim() == 4 && first.size(1) == kNumAffordances + 1, "combine_rank_probabilities",
              "each branch must be [D, 8, M, M], got " + shape_str(first.shape()));
  const int64_t d_count = first.size(0), plane = first.size(2) * first.size(3);
  for (const Tensor& p : probs)
    check_shape(p.shape() == first.shape(), "combine_rank_probabilities",
                "the branches' shapes differ: " + shape_str(p.shape()) + " and " + shape_str(first.shape()));
  Tensor out({d_count, kNumAffordances, first.size(2), first.size(3)});
  float* o = out.data();
  for (int64_t d = 0; d < d_count; ++d)
    for (int a = 0; a < kNumAffordances; ++a) {
      float* dst = o + (d * kNumAffordances + a) * plane;
      std::fill(dst, dst + plane, 0.f);
      float weight = 1.f;
      for (const Tensor& p : probs) {
        const float* src = p.data() + (d * (kNumAffordances + 1) + a + 1) * plane;
        for (int64_t i = 0; i < plane; ++i) dst[i] += weight * src[i];
        weight *= 0.5f;
      }
      for (int64_t i = 0; i < plane; ++i) dst[i] = std::min(dst[i], 1.f);
    }
  return out;
}

AffordanceMaps AffContext::infer(const Tensor& image, float image_scale, int out_h, int out_w,
                                 ForwardProfile* profile) const {
  check_shape(image.dim() == 4 && image.size(0) == 1 && image.size(1) == 3, "AffContext::infer",
              "image must be [1, 3, H, W], got " + shape_str(image.shape()));
  NoGradGuard no_grad;
  if (profile) *profile = ForwardProfile{};
  PastedMaps pasted = paste_detections(image, image_scale, out_h, out_w, profile);
  if (config_.test_flip) {
    // Test-time flip: the mirrored image's maps, mirrored back, averaged with these; the detections listed are
    // the unmirrored pass's. A pixel inside only one pass's box stays background (its average cannot win).
    PastedMaps mirrored = paste_detections(mirror_image(image), image_scale, out_h, out_w, profile);
    const auto average = [](cv::Mat& into, const cv::Mat& mirrored_map) {
      cv::Mat back;
      cv::flip(mirrored_map, back, 1);
      cv::addWeighted(into, 0.5, back, 0.5, 0.0, into);
    };
    average(pasted.background, mirrored.background);
    for (int a = 0; a < kNumAffordances; ++a) average(pasted.probability[a], mirrored.probability[a]);
    for (size_t a = 0; a < pasted.ranked.size(); ++a) average(pasted.ranked[a], mirrored.ranked[a]);
  }

  AffordanceMaps maps;
  maps.label = cv::Mat::zeros(out_h, out_w, CV_8UC1);
  maps.probability = std::move(pasted.probability);
  maps.ranked = std::move(pasted.ranked);
  maps.detections = std::move(pasted.detections);
  if (maps.detections.empty()) return maps;
  for (int y = 0; y < out_h; ++y) {
    const float* bg = pasted.background.ptr<float>(y);
    uint8_t* label = maps.label.ptr<uint8_t>(y);
    for (int x = 0; x < out_w; ++x) {
      float best = bg[x];
      uint8_t arg = 0;
      for (int a = 0; a < kNumAffordances; ++a) {
        const float p = maps.probability[a].ptr<float>(y)[x];
        if (p > best) {
          best = p;
          arg = static_cast<uint8_t>(a + 1);
        }
      }
      label[x] = arg;
    }
  }
  return maps;
}

AffContext::PastedMaps AffContext::paste_detections(const Tensor& image, float image_scale, int out_h, int out_w,
                                                    ForwardProfile* profile) const {
  const AffContextConfig& c = config_;
  const int height = static_cast<int>(image.size(2)), width = static_cast<int>(image.size(3));
  Rng unused_rng(0);  // dropout is off at inference, so nothing is drawn
  auto part = [profile](PartCost ForwardProfile::*member) { return profile ? &(profile->*member) : nullptr; };
  PartTimer timer(part(&ForwardProfile::backbone));
  Variable features = backbone_->forward(Variable(image));
  timer.restart(part(&ForwardProfile::rpn));
  const RpnOutput rpn = rpn_->forward(features);
  timer.restart(part(&ForwardProfile::targets));
  const std::vector<Box> anchors = shift_anchors(base_anchors_, rpn.height, rpn.width, c.feat_stride());
  ProposalOptions po{c.rpn_pre_nms_test, c.rpn_post_nms_test, static_cast<float>(c.rpn_nms),
                     static_cast<float>(c.rpn_min_size)};
  const std::vector<float> rpn_scores = object_probabilities(rpn.logits.value());
  const Proposals proposals =
      generate_proposals(Tensor::from_data({static_cast<int64_t>(rpn_scores.size())}, rpn_scores.data(),
                                           static_cast<int64_t>(rpn_scores.size())),
                         rpn.deltas.value(), anchors, height, width, image_scale, po);

  PastedMaps maps;
  maps.background = cv::Mat(out_h, out_w, CV_32FC1, cv::Scalar(1.0f));
  for (int a = 0; a < kNumAffordances; ++a) maps.probability.push_back(cv::Mat::zeros(out_h, out_w, CV_32FC1));
  if (c.multi)
    for (int a = 0; a < kNumAffordances; ++a) maps.ranked.push_back(cv::Mat::zeros(out_h, out_w, CV_32FC1));
  if (proposals.boxes.empty()) return maps;

  // ---- detections: score (objectness, or the best class), box decode, NMS, threshold ----
  const RoIAlignOptions ro = roi_options(c);
  if (profile) profile->detection_rois = static_cast<int>(proposals.boxes.size());
  timer.restart(part(&ForwardProfile::detection));
  const DetectionOutput det = detection_->forward(roi_align(features, proposals.boxes, ro), unused_rng);
  timer.restart(part(&ForwardProfile::targets));
  const RoiScores roi_scores = score_rois(c, det);
  const std::vector<float>& scores = roi_scores.scores;
  const std::vector<int>& classes = roi_scores.classes;
  const std::vector<Box> boxes = decode_detection_boxes(c, det.deltas.value(), proposals.boxes, classes, height, width);
  const std::vector<int> chosen = choose_detections(c, boxes, scores);
  if (chosen.empty()) return maps;

  std::vector<Box> det_boxes;
  for (int i : chosen) det_boxes.push_back(boxes[i]);
  // ---- masks: [D, 8, M, M] probabilities from the (rank-1) mask branch; Multi's ranked maps from all ----
  if (profile) profile->mask_rois = static_cast<int>(det_boxes.size());
  timer.restart(part(&ForwardProfile::mask));
  const Variable mask_features = roi_align(features, det_boxes, ro);
  std::vector<Tensor> branch_probs;
  for (size_t r = 0; r < (c.multi ? masks_.size() : size_t{1}); ++r)
    branch_probs.push_back(softmax(masks_[r]->forward(mask_features), 1).value());
  const Tensor& probs = branch_probs.front();
  std::optional<Tensor> ranked;
  if (c.multi) ranked = combine_rank_probabilities(branch_probs);
  timer.restart(part(&ForwardProfile::targets));

  // Paste each detection's 8 probability maps into its box (bilinear), combining detections by max for the
  // affordances and by min for the background (infer() takes the per-pixel argmax).
  for (size_t d = 0; d < chosen.size(); ++d) {
    const PasteBox paste = paste_box(det_boxes[d], image_scale, out_h, out_w);
    Detection detection;
    detection.box = paste.box;
    detection.score = scores[chosen[d]];
    if (c.class_aware()) detection.category = classes[chosen[d]] - 1;
    maps.detections.push_back(detection);
    if (paste.roi.width <= 0 || paste.roi.height <= 0) continue;
    paste_mask_maps(probs, static_cast<int64_t>(d), paste, maps.background, maps.probability);
    if (ranked) paste_ranked_maps(*ranked, static_cast<int64_t>(d), paste, maps.ranked);
  }
  return maps;
}

}  // namespace affctx
