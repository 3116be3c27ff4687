// The two evaluation protocols of docs/design/evaluation.md over a test side: the per-affordance weighted F-measure of
// the predicted label map, and the ranked weighted F-measure of the continuous affordance probability maps.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "datasets/umd_format.h"

namespace affctx::eval {

inline constexpr int kNumRanks = 9;        // R in the reference code

using AffordanceScores = std::array<std::optional<double>, kNumAffordances>;  // index a - 1; empty = no score

// Names in id order: display names ("wrap-grasp") and the keys used in JSON, CSV and paper_tables.csv
// ("wrap_grasp").
const std::array<std::string_view, kNumAffordances>& affordance_names();
const std::array<std::string_view, kNumAffordances>& affordance_keys();

// Per-affordance protocol for one image: WFb(pred_label == a, gt_label == a) for each affordance a present in
// gt_label, no score for the others. pred_label, gt_label: CV_8UC1 label maps (0..7), same size.
AffordanceScores score_affordances(const cv::Mat& pred_label, const cv::Mat& gt_label);

// Ranked protocol for one image: R_a = Σ_{r=1..R} ω_r · WFb(prob[a-1], gt_rank[a-1] == r), ω_r = 2^-r / Σ 2^-r',
// a rank absent from the image adding 0; no score where gt_rank[a-1] has no rank 1..R (a is absent).
// prob: 7 CV_32FC1 maps in [0, 1]; gt_rank: 7 CV_8UC1 rank maps (0 = not present); all the same size.
AffordanceScores score_ranked(const std::vector<cv::Mat>& prob, const std::vector<cv::Mat>& gt_rank);

// One test image as the evaluator sees it. prob and gt_rank may be empty (no ranked score for this image).
struct EvalImage {
  std::string id;                // e.g. "cup_01_00000003"
  cv::Mat pred_label;            // CV_8UC1, 0..7
  cv::Mat gt_label;              // CV_8UC1, 0..7
  std::vector<cv::Mat> prob;     // 7 x CV_32FC1 in [0, 1], affordance a at index a - 1
  std::vector<cv::Mat> gt_rank;  // 7 x CV_8UC1, rank of affordance a at each pixel, 0 = not present
};

struct ImageScores {
  std::string id;
  AffordanceScores fmeasure;
  AffordanceScores ranked;  // all empty when the image had no probability maps or ranks
};

// A protocol's table: the mean per affordance over the images that have a score for it, and "average", the
// mean over the affordances that have one (all 7 on the real test side).
struct ProtocolTable {
  AffordanceScores per_affordance;
  std::optional<double> average;
  std::array<int, kNumAffordances> image_counts{};  // images that entered each mean
};

// Correct averaging: each affordance's mean is over the images containing it.
// legacy_umd_averaging reproduces the widely copied MATLAB script, whose per-image score array was initialised
// once (to NaN) outside the affordance loop: an image lacking affordance a keeps its score of the last earlier
// affordance it had and enters a's nanmean. The ranked table is unaffected by the switch (never had that bug).
ProtocolTable summarise_fmeasure(const std::vector<ImageScores>& images, bool legacy_umd_averaging);
ProtocolTable summarise_ranked(const std::vector<ImageScores>& images);

// Collects images and scores them in batches, in parallel over images (OpenMP); per-image scores come back in
// the order the images were added and are identical to a serial run (each image is scored independently).
// Holds at most batch_size images (about 12 MB each at 640x480 with probability maps) at a time.
class ProtocolAccumulator {
 public:
  // threads <= 0: OpenMP's default; batch_size <= 0: 4 images per thread.
  explicit ProtocolAccumulator(int threads = 0, int batch_size = 0);

  void add_image(EvalImage image);                // validates sizes/types now; throws std::invalid_argument
  const std::vector<ImageScores>& finish();       // scores what is still buffered; idempotent
  const std::vector<ImageScores>& scores() const { return scores_; }  // scored so far, in order

 private:
  void score_pending();

  int threads_;
  size_t batch_size_;
  std::vector<EvalImage> pending_;
  std::vector<ImageScores> scores_;
};

}  // namespace affctx::eval
