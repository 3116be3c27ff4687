// A trained AffContext as a function of one RGB-D frame. Loads a run (or weights + config) once, then maps a
// colour image and its depth, of any size, to the objects found (box, score, a class-aware model's category, what
// each affordance covers inside the box), the full-image label map and the seven probability maps: the config's
// preprocessing (depth in the blue channel, its depth mode and sizes), the network, and the config's zoomed
// second pass (eval.zoom). Used by `affctx eval`, `affctx infer` and the arm.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "datasets/preprocess.h"
#include "model/trained_model.h"

namespace affctx::train {

// One detected object, in the frame's own pixels.
struct PredictedObject {
  Box box{};               // x1, y1, x2, y2, corners inclusive (layers/boxes.h)
  // The detection's score, which ranks the objects: the objectness, or for a class-aware model
  // (model.detector: classes) the probability of `category`.
  float objectness = 0;
  int category = -1;       // a class-aware model's category (datasets::umd_categories() index); -1: objectness
  std::array<int, kNumAffordances> pixels{};             // label-map pixels of affordance id a+1 inside the box
  std::array<float, kNumAffordances> mean_probability{};  // its mean probability over those pixels (0: none)
  bool zoomed = false;     // found by the zoomed second pass
  int affordance_pixels() const;  // all affordance pixels inside the box
};

struct Prediction {
  std::vector<PredictedObject> objects;  // by objectness, highest first
  cv::Mat label;                         // CV_8UC1, frame size, 0 background, 1..7 affordance ids
  std::vector<cv::Mat> probability;      // 7 x CV_32FC1, frame size; [a] is affordance id a+1
  // Multi only (empty otherwise): its three rank branches combined per affordance (layers/affcontext.h:
  // combine_rank_probabilities), what the ranked protocol scores; `probability` and `label` are the rank-1 branch's.
  std::vector<cv::Mat> ranked;
  cv::Rect zoom_window;                  // the second pass's window; empty when there was none
  bool support_plane_found = true;       // depth_mode table: false when the frame's depth showed no plane
  // depth_mode table: the planes preprocessing found in the frame's depth (datasets::find_planes), so the arm's
  // geometry chooses the support under each object from them instead of fitting again; empty in the other modes.
  datasets::PlaneCandidates support_planes;
  double seconds = 0;                    // preprocessing and inference
};

// Where a command's model comes from: --run DIR, or --weights W.h5 with --config C.yaml.
struct ModelSource {
  std::string run, config, weights;
  // Throws std::invalid_argument "<command>: give either --run DIR, or both --weights W.h5 and --config C.yaml"
  // unless exactly one of the two forms is given.
  void check(const std::string& command) const;
};

struct PredictorOptions {
  std::optional<float> zoom;  // the second pass's zoom; unset: the config's eval.zoom
  std::vector<std::string> overrides;  // --set KEY=VALUE applied to the config
};

class Predictor {
 public:
  explicit Predictor(TrainedModel trained, PredictorOptions options = {});
  // A run folder (config.yaml + weights.h5 or its newest checkpoint), or explicit files. Throw naming the file.
  static Predictor from_run(const std::filesystem::path& run_dir, PredictorOptions options = {});
  static Predictor from_files(const std::filesystem::path& config, const std::filesystem::path& weights,
                              PredictorOptions options = {});
  // Either of the two, as the source says (checked first).
  static Predictor from_source(const ModelSource& source, const std::string& command, PredictorOptions options = {});

  // bgr: CV_8UC3; depth: CV_16U millimetres (0 missing) or CV_32F (0 or NaN missing), the same size, registered to
  // the colour image. Frames of another size than the config's data.frame_size are fine (table mode scales the
  // intrinsics with them). Throws std::invalid_argument naming `what` (e.g. the file) on an empty image, a wrong
  // type or a size mismatch.
  Prediction predict(const cv::Mat& bgr, const cv::Mat& depth, const std::string& what = "frame") const;

  const Experiment& experiment() const { return trained_.experiment; }
  const AffContext& model() const { return *trained_.model; }
  const std::filesystem::path& weights() const { return trained_.weights; }
  float zoom() const { return zoom_; }

 private:
  TrainedModel trained_;
  float zoom_ = 0;
};

// The objects' per-affordance pixel counts and mean probabilities, recounted on `label` / `probability`.
void count_affordances(const cv::Mat& label, const std::vector<cv::Mat>& probability, PredictedObject& object);

}  // namespace affctx::train
