// The paper's manipulation trials in simulation: for each object (row) of an experiment class, `trials` table-top
// scenes (sim/tabletop.h) are rendered through the arm's camera, and each method (an affordance detector, or the
// ground truth as a perfect one) runs the whole chain on them: inference, the chosen detection's geometry, the
// primitive (or, for the compound tasks, the PDDL plan), IK, execution on the simulated arm. Success is judged from
// the scene's ground truth (trials/trial_checks.h). A trial counts at three consecutive stages, as the paper's tables:
//   perception  the target affordance was found on the right object (compound tasks: the goal's objects were
//               named and lie on the right objects)
//   plan        the geometry gave a target (compound tasks: the planner found a plan, valid on the true scene)
//   act         execution completed the task: IK and the joint limits held, nothing collided, the check passed
// The classes (scenario):
//   seen      knife, spoon (grasp); mug, cup (contain); turner, shovel (support); each as an instance like the
//             training set's ("similar") and one in colours and textures outside it ("dissimilar")
//   multiple  the same six with two more objects that lack the target affordance
//   unseen    the ten objects that never appear in training
//   task      hammer and tenderizer pound a peg, knife and letter opener cut a string (grasp + tool use)
//   pddl      the four compound tasks, with a class-aware detector, the state keeper between their phases
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "robot/act.h"
#include "planning/association.h"
#include "trials/trial_checks.h"
#include "sim/tabletop.h"
#include "model/predictor.h"

namespace affctx::arm {

// One row of a table.
struct TrialCase {
  std::string scenario;    // "seen" | "multiple" | "unseen" | "task" | "pddl"
  std::string row;         // the paper's row name (eval/data/paper_manipulation.csv): "knife", "juice bottle", ...
  std::string similar;     // seen: "yes" | "no"; else ""
  std::string affordance;  // as the paper's table: "grasp", "contain", "grasp+pound", ...
  std::string object;      // the scene's target object (sim/tabletop.h name); pddl: ""
  std::string task;        // arm task (robot/act.h) for the single tasks; pddl: "bowl" | "scoop" | "plate-bowl" | "two-containers"
  std::string prop;        // task: "peg" | "string"; pddl scoop: "beans"
  std::string id() const;  // "seen/knife/similar", unique within the cases
};

// "seen", "multiple", "unseen", "task", "pddl".
const std::vector<std::string>& scenario_names();
// The rows of a scenario ("all": every scenario's, in the order above). Throws std::invalid_argument naming an
// unknown one.
std::vector<TrialCase> trial_cases(const std::string& scenario);

struct TrialOptions {
  uint64_t seed = 1;
  ActConfig config;            // arm, camera placement (act.world_from_base), act options
  CheckOptions checks;
  // Execution noise, off by default: the object slips along the closing fingers' normal in the hand by a normal
  // offset of this deviation (m) at each grasp; the objects move on the table between perception and execution
  // by a normal offset (m) and turn (degrees).
  double grasp_slip = 0;
  double pose_jitter = 0, yaw_jitter_deg = 0;
  bool pictures = true;
};

// The scene of trial `trial` (0-based) of a case: a function of the case, the trial and the seed alone, so every
// method sees the same scenes. The camera is the arm's default eye-to-hand pose (robot/camera.h) with the base at
// act.world_from_base's default.
sim::TabletopScene trial_scene(const TrialCase& c, int trial, uint64_t seed);

// What a method sees with: a prediction on a frame (the affordance detector), and for the compound tasks the
// classes of its detections (from a class-aware detector by association, or the truth).
struct TrialMethod {
  std::string name;  // "AffContext", "ground truth", ...
  // The affordance detector; empty for the ground-truth method.
  std::function<train::Prediction(const cv::Mat& bgr, const cv::Mat& depth)> predict;
  // The class-aware detector's boxes on a frame (pddl); empty: the method names nothing (and the compound tasks
  // fail Perception), unless it is the ground truth.
  std::function<std::vector<ClassDetection>(const cv::Mat& bgr, const cv::Mat& depth)> classes;
  bool truth() const { return !predict; }
};

struct TrialResult {
  TrialCase c;
  std::string method;
  int trial = 0;
  bool perception = false, plan = false, act = false;
  std::string stage;    // the stage that failed: "perception" | "plan" | "act"; "" when the task was done
  std::string failure;  // a short kind: "no-detection", "wrong-object", "geometry", "ik", "collision-table", ...
  std::string message;  // what was measured
  nlohmann::json log;   // the per-trial record (format affctx-trial-1)
  cv::Mat picture;      // the frame, the predicted labels, chosen points, the arm's path; the truth beside it
  double seconds = 0;
};

// One trial of one method on a rendered scene.
TrialResult run_trial(const TrialCase& c, int trial, const sim::TabletopScene& scene,
                      const sim::TabletopFrame& frame, const TrialMethod& method, const TrialOptions& options);

}  // namespace affctx::arm
