// The evaluation of a trained run on one side of its split, as `affctx eval` runs it: every frame through the
// Predictor (the config's preprocessing, the network and its zoomed second pass), scored against the full-
// resolution ground truth (weighted F-measure, and the ranked one for ranked variants), written as DIR/eval/
// (eval/report.h), with progress on `log`. For a class-aware model (model.detector: classes) also the detection
// accuracy (eval/detection_accuracy.h): DIR/eval/detection_accuracy.csv and scores.json's "detection_accuracy".
// Then, unless turned off, the gallery (eval/gallery.h): the best, median and worst frame of each affordance,
// predicted again, as DIR/eval/gallery.json and DIR/eval/gallery/.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>

#include <nlohmann/json.hpp>

#include "model/predictor.h"

namespace affctx::eval {

struct EvaluationOptions {
  std::filesystem::path out_dir;  // DIR of DIR/eval/ (required)
  std::string side;               // "test" | "train"; empty: the config's eval.side
  int limit = -1;                 // first N frames only; < 0: the config's eval.limit; 0: all
  int overlays = -1;              // qualitative overlays; < 0: the config's eval.overlays
  bool legacy_umd_averaging = false;
  // The gallery; off here or in the config's eval.gallery: none, and an earlier one is removed (it would show
  // another evaluation's frames).
  bool gallery = true;
  std::ostream* log = nullptr;    // progress and the summary; nullptr: quiet
  // Frames predicted at once, each on a thread of its own with one OpenMP thread (the network of one frame gains
  // little from a second thread; two frames at once use both cores); 0: one per core. Scores do not depend on it.
  int workers = 0;
};

// The frames are read and predicted by options.workers threads sharing the Predictor (its predict() is const and
// keeps no state), scored in frame order on the calling thread. Returns the scores.json content. Throws std::runtime_error when the side has no frames, and the loader's errors
// (naming the file) on a bad frame.
nlohmann::json evaluate(const train::Predictor& predictor, const EvaluationOptions& options);

}  // namespace affctx::eval
