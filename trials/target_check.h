// How far the targets computed from a model's predictions lie from the truth, over the frames of a rendered
// dataset (the 3D synthetic world writes each frame's scene JSON): for every frame whose tool has a grasp, contain
// or support part, the chain of `affctx act` up to the target (robot/act.h: perceive) on the frame's prediction,
// then
//   grasp    the grasp point's distance outside the nearest true grasp part (0: inside the handle)
//   contain  the place point's horizontal distance from the nearest true contain part's centre (its opening)
//   support  the place point, less the clearance, its distance outside the nearest true support part
// in millimetres, with the frames where no target came out counted by reason. `affctx targets` prints it.
#pragma once

#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "robot/act.h"
#include "model/predictor.h"

namespace affctx::arm {

struct ErrorStats {
  int frames = 0;                      // frames whose truth has the affordance
  std::vector<double> errors_mm;       // one per frame with a target
  std::map<std::string, int> failures;  // "perception", "geometry: too_few_points", ...
  double median() const;
  double mean() const;
  double quantile(double q) const;
  double fraction_within(double mm) const;  // of the frames with a target
};

struct TargetCheckReport {
  std::map<std::string, ErrorStats> by_task;  // "grasp", "contain", "support"
  int frames = 0;
  nlohmann::json to_json() const;
  std::string table() const;  // markdown
};

struct TargetCheckOptions {
  std::string side = "test";
  int limit = 0;                 // first N frames (0: all)
  std::ostream* log = nullptr;   // progress
};

// The predictor's config names the dataset (data.root, its split). Throws std::runtime_error when a frame has no
// scene JSON (not a rendered dataset) or the side has no frames.
TargetCheckReport check_targets(const train::Predictor& predictor, const ActConfig& config,
                                const TargetCheckOptions& options);

}  // namespace affctx::arm
