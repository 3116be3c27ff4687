// What `affctx infer` writes for one frame, as library functions (the arm's `affctx act` and the tests use them):
//   DIR/detections.json   {"format": "affctx-detections-1", "image": .., "depth": .., "width", "height",
//                          "weights": .., "zoom_window": [x, y, w, h] | null, "support_plane_found", "seconds",
//                          "detections": [{"box": [x1, y1, x2, y2], "objectness", "zoomed",
//                                          "affordances": {"grasp": {"pixels", "mean_probability"}, ...}}]}
//                         boxes in the frame's pixels, corners inclusive; objects by objectness, highest first.
//                         A class-aware model's detections also hold "class" (the category's name, "mug") and
//                         "score" (its probability, which is also what "objectness" holds for them)
//   DIR/label.png         CV_8U label ids 0..7 (0 background), the frame's size
//   DIR/overlay.png       the frame with the labels in the paper's colours, boxes numbered as in the JSON
//   DIR/maps/<key>.png    with maps: each affordance's probability, 16-bit (0..65535 = 0..1)
// Every file is written atomically.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "model/predictor.h"

namespace affctx::eval {

struct PredictionSource {
  std::string image, depth, weights;  // paths, recorded in the JSON
};

nlohmann::json prediction_to_json(const train::Prediction& prediction, const PredictionSource& source);
// The objects of a detections.json (boxes, objectness, per-affordance pixels and mean probability, and the
// category of a detection with "class"; "score" stands in for a missing "objectness"); throws std::runtime_error
// naming `what` on another format, a missing key or a class that is not one of the 17 categories.
std::vector<train::PredictedObject> objects_from_json(const nlohmann::json& j, const std::string& what);

// A prediction written before (write_prediction, or any labeller's output in its format): DIR/detections.json and
// DIR/label.png, which must be frame_size; no probability maps. Throws std::runtime_error naming the file.
train::Prediction read_prediction(const std::filesystem::path& dir, const cv::Size& frame_size);

// The overlay: labels blended in the paper's colours, each box drawn with its rank, class (if any) and score.
cv::Mat render_prediction(const cv::Mat& bgr, const train::Prediction& prediction);

// One line per object: "#1 box [x1 y1 x2 y2] objectness 0.98: grasp 1200 px (p 0.91), ...", for a class-aware
// model's "#1 mug box [x1 y1 x2 y2] score 0.98: ...".
std::string describe_object(const train::PredictedObject& object, int rank);

void write_prediction(const std::filesystem::path& dir, const train::Prediction& prediction, const cv::Mat& bgr,
                      const PredictionSource& source, bool maps);

}  // namespace affctx::eval
