// The evaluated-run directory: what `affctx eval` writes and `affctx tables` reads.
//
//   DIR/eval/scores.json    {"format": "affctx-eval-1", "method": "AffContext",
//                            "variant": {"attention": true, "attribute": true, "mask_loss": "...", ...},
//                            "data": {"kind": "synthetic" | "umd" (recognisably the real dataset) | "umd_format", "split": "category" | "instance",
//                                     "side": "test" | "train"},
//                            "images": N, "legacy_umd_averaging": false,
//                            "fmeasure": {"grasp": x, "cut": x, ..., "wrap_grasp": x, "average": x},
//                            "fmeasure_images": {"grasp": n, ...},
//                            "ranked": {...same keys...}, "ranked_images": {...}     (only for ranked runs)
//                            "timing": {"scoring_seconds": s, ...whatever the caller adds}}
//                           an affordance without any scored image is null.
//   DIR/eval/per_image.csv  image,fmeasure_grasp,...,fmeasure_wrap_grasp,ranked_grasp,...,ranked_wrap_grasp
//                           (an empty cell = no score: the affordance is absent from that image)
//   DIR/eval/scores.md      the same tables for people
//   DIR/eval/overlays/<image>.png  prediction | ground truth in the paper's colours, for a sample of images
//   DIR/eval/gallery.json, gallery/  the best, median and worst frame per affordance (eval/gallery.h; written by
//                           eval/evaluate.h, which predicts those frames again)
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "eval/protocol.h"

namespace affctx::eval {

// What was evaluated; goes verbatim into scores.json and into the note of the run's row in the tables.
struct RunInfo {
  std::string method = "AffContext";
  nlohmann::json variant = nlohmann::json::object();  // attention, attribute (booleans), mask_loss, ...
  std::string data_kind;  // "synthetic", "umd" (recognisably real: datasets/provenance.h) or "umd_format"
  std::string split;                                   // "category" (the paper's) or "instance"
  std::string side = "test";                           // "test" or "train"
};

struct ReportOptions {
  bool legacy_umd_averaging = false;  // the fmeasure table averages as the old MATLAB script (see protocol.h)
  int overlay_every = 50;             // an overlay for image 0, k, 2k, ... (0: none)
  int overlay_limit = 20;             // at most this many overlays
  int threads = 0;                    // scoring threads (0: OpenMP's default)
  int batch_size = 0;                 // images held before a parallel scoring pass (0: 4 per thread)
};

// Collects the evaluation of one run and writes DIR/eval/. Call add_image for every image (any order; the
// CSV keeps it), then finish once. Every file is written atomically (a temporary next to it, then a rename).
class EvalReport {
 public:
  // Throws std::invalid_argument on an unknown data kind or side.
  EvalReport(std::filesystem::path run_dir, RunInfo info, ReportOptions options = {});

  // image: as in protocol.h; bgr: the input image (CV_8UC3) for the overlay, or empty (overlay on grey).
  void add_image(EvalImage image, const cv::Mat& bgr = cv::Mat());

  // Scores what is left and writes scores.json, scores.md, per_image.csv. extra is merged into scores.json
  // (e.g. {"timing": {"inference_seconds": 12.5}}). Returns the scores.json content.
  nlohmann::json finish(const nlohmann::json& extra = nlohmann::json::object());
  // Every image's scores, in the order added (complete after finish).
  const std::vector<ImageScores>& image_scores() const { return accumulator_.scores(); }

  std::filesystem::path eval_dir() const { return run_dir_ / "eval"; }

 private:
  std::filesystem::path run_dir_;
  RunInfo info_;
  ReportOptions options_;
  ProtocolAccumulator accumulator_;
  int images_added_ = 0;
  int overlays_written_ = 0;
  double scoring_seconds_ = 0.0;
  bool finished_ = false;
};

// The paper's overlay colours in BGR, indexed by affordance id (0 = background, unused): red grasp, green cut,
// yellow scoop, dark blue contain, purple pound, orange support, blue wrap-grasp.
const std::array<cv::Vec3b, kNumAffordances + 1>& affordance_colours_bgr();

// bgr: CV_8UC3 (or empty: grey), label: CV_8UC1 0..7 -> CV_8UC3, labelled pixels blended half with their colour.
cv::Mat render_overlay(const cv::Mat& bgr, const cv::Mat& label);
// Prediction overlay | ground-truth overlay, side by side, each captioned.
cv::Mat render_comparison(const cv::Mat& bgr, const cv::Mat& pred_label, const cv::Mat& gt_label);
// Input | prediction overlay | ground-truth overlay, captioned "input", "prediction", "ground truth", each panel
// shrunk (never enlarged) to at most max_width / 3 pixels wide, for the gallery (eval/gallery.h). bgr: CV_8UC3 of
// the label maps' size, or empty (grey); throws std::invalid_argument when the two label maps differ in size.
cv::Mat render_strip(const cv::Mat& bgr, const cv::Mat& pred_label, const cv::Mat& gt_label, int max_width = 960);

// An image id as a file name (overlays, gallery): characters other than letters, digits, '-', '_', '.' become '_'.
std::string image_file_name(const std::string& id);

// scores.json's content for one run (see the layout above).
nlohmann::json scores_to_json(const RunInfo& info, size_t images, const ProtocolTable& fmeasure,
                              const std::optional<ProtocolTable>& ranked, bool legacy_umd_averaging);

}  // namespace affctx::eval
