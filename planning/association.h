// Associating a class-aware detector's boxes with the affordance detector's, as the paper does where a task names
// an object: by overlap (IoU) and similar size, one to one, best overlap first. Boxes either side that find no
// partner are reported, not dropped silently.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "layers/boxes.h"
#include "model/predictor.h"

namespace affctx::arm {

// One box of a class-aware detector, in the frame's pixels (corners inclusive, as layers/boxes.h).
struct ClassDetection {
  std::string category;  // lower case: "knife", "bowl", ...
  Box box{};
  float score = 0;
};

// A class-aware detector's output: a JSON array of {"class", "box": [x1, y1, x2, y2], "score"}, or an object whose
// "detections" array holds such entries (`affctx infer` on a class model writes that; other keys are ignored).
// Throws std::runtime_error naming the file and the entry for a missing key, a box that is not four finite numbers
// with x2 >= x1 and y2 >= y1, or a score outside [0, 1].
std::vector<ClassDetection> read_class_detections(const std::filesystem::path& file);

// A class-aware model's detections (model.detector: classes) as class boxes: each object's category name, box and
// score.
std::vector<ClassDetection> class_detections(const train::Prediction& prediction);

// The class-aware detector of a training run folder (model.detector: classes), for naming the objects a task
// names. Another kind of run is std::invalid_argument "<what> <run> is not a class-aware model (model.detector:
// classes)"; `what` says where the run was given ("plan: --detector-run").
train::Predictor load_class_detector(const std::filesystem::path& run, const std::string& what);

struct AssociationOptions {
  double min_iou = 0.5;         // a pair overlaps at least this much
  double max_size_ratio = 2.0;  // and the larger box's area is at most this times the smaller's
  double min_score = 0.5;       // class detections below this score are not used (reported as unmatched)
};

struct Association {
  std::vector<int> class_of_object;  // per affordance detection: the matched class detection, or -1
  std::vector<float> iou;            // per affordance detection: the pair's IoU (0 when unmatched)
  std::vector<int> unmatched_objects, unmatched_classes;  // indices, ascending
};

// Greedy one-to-one matching by IoU, highest first, among the pairs that pass the options. Throws
// std::invalid_argument for options outside (0, 1], [1, inf), [0, 1].
Association associate(const std::vector<Box>& objects, const std::vector<ClassDetection>& classes,
                      const AssociationOptions& options = {});

}  // namespace affctx::arm
