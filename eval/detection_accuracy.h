// Detection accuracy of a class-aware detector (model.detector: classes, the AffNet baseline) on one side of a
// split. Per ground-truth object: detected when some detection overlaps it with IoU >= iou_threshold (detection
// recall), correct when the best-scoring of those has the object's category (top-1 class accuracy, over all gt
// objects, so a missed object counts as wrong). Per frame: whether the frame's top-scoring detection, wherever it
// lies, has the category of the frame's object (a frame without detections counts as wrong). Tallied per UMD
// category (datasets::umd_categories() order) and overall.
//
//   DIR/eval/detection_accuracy.csv  category,objects,detected,recall,correct,accuracy,frames,frames_top_correct,
//                                    frame_accuracy; one row per category with objects on that side, then
//                                    "overall"; written atomically
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "datasets/umd_format.h"
#include "model/predictor.h"

namespace affctx::eval {

struct DetectionCounts {
  int objects = 0;             // ground-truth objects
  int detected = 0;            // with a detection of IoU >= the threshold
  int correct = 0;             // whose best-scoring such detection has the object's category
  int frames = 0;
  int frames_top_correct = 0;  // frames whose top-scoring detection has the right category
  // Fractions of objects / frames; NaN when there are none.
  double recall() const;
  double accuracy() const;
  double frame_accuracy() const;
  DetectionCounts& operator+=(const DetectionCounts& other);
};

class DetectionAccuracy {
 public:
  explicit DetectionAccuracy(float iou_threshold = 0.5f);

  // One frame and its object (UMD frames show one each). gt_box: corners inclusive, in the frame's pixels, as the
  // detections' boxes; gt_category: index into umd_categories(). detections: a class model's objects (category
  // >= 0, score in `objectness`), in any order. Throws std::invalid_argument for a category out of range.
  void add_frame(const Box& gt_box, int gt_category, const std::vector<train::PredictedObject>& detections);

  const DetectionCounts& category(int index) const { return per_category_.at(index); }
  DetectionCounts overall() const;
  float iou_threshold() const { return iou_threshold_; }

  // {"iou_threshold": 0.5, "overall": {"objects", "detected", "recall", "correct", "accuracy", "frames",
  //  "frames_top_correct", "frame_accuracy"}, "per_category": {"bowl": {...}, ...}}; a fraction without any
  // object or frame is null; categories without objects are left out.
  nlohmann::json to_json() const;
  std::string to_csv() const;
  // The table for people: one row per category with objects, then overall.
  std::string table() const;
  // DIR/detection_accuracy.csv, atomically.
  void write_csv(const std::filesystem::path& dir) const;

 private:
  float iou_threshold_;
  std::vector<DetectionCounts> per_category_;  // indexed like umd_categories()
};

}  // namespace affctx::eval
