// One frame to a kept state, the steps `affctx plan` and the compound trials share, in their order:
//   (a) name_detections    the detections named by a class-aware detector's boxes (association)
//   (b) frame_geometry     every detection's geometry, the frame's support planes found once: positions, targets
//   (c) frame_scene        the symbolic scene (prediction, names, positions, props), merged with a kept state
//   (d) task_problem       the goal's problem for the shipped domain; plan_task plans it (validated)
//   (e) execute_task_plan  the plan through the arm's primitives on a driver (make_driver), from the ready pose
//   (f) keep_executed_state  the state to keep: the plan's end, or the state after the steps that were executed
// A caller puts what it checks or prints between the steps (the trials judge each one against the scene's truth).
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "model/predictor.h"
#include "planning/association.h"
#include "planning/plan_execution.h"
#include "planning/state_keeper.h"
#include "planning/symbolic_scene.h"
#include "planning/task_planning.h"
#include "robot/act.h"
#include "robot/affordance_geometry.h"
#include "robot/camera.h"
#include "robot/driver.h"

namespace affctx::arm {

// ---- (a) names ----

struct DetectionNames {
  std::vector<std::string> categories;  // per detection: its class box's category, "" when none matched
  Association association;
  // One line per box left over on either side: "detection #2 has no class box (IoU >= 0.5)", "class box 1 (bowl,
  // score 0.4) matches no affordance detection".
  std::vector<std::string> report;
};

// The prediction's detections matched one to one with a class-aware detector's boxes (associate()).
DetectionNames name_detections(const train::Prediction& prediction, const std::vector<ClassDetection>& classes,
                               const AssociationOptions& options = {});

// ---- (b) geometry ----

struct FrameGeometry {
  std::map<int, ObjectGeometry> objects;                  // per detection index: what execution takes targets from
  std::vector<std::optional<Eigen::Vector3d>> positions;  // per detection: its points' centroid, none without points
};

// detection_geometry() of every detection, the support under each chosen from the frame's planes, found once
// (frame_planes(), the prediction's own where they are the camera's). depth_mm: CV_16U, the label map's size.
FrameGeometry frame_geometry(const train::Prediction& prediction, const cv::Mat& depth_mm, const Camera& camera,
                             const GeometryOptions& options = {});

// ---- (c) the symbolic scene ----

// A task prop at a point in the base frame: kind "peg" | "string" | "beans" (add_prop names it).
struct PropAt {
  std::string kind;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

// scene_from_prediction(), the props added in order, then merge_kept_state() with `kept` when there is one (the
// result's report: the state keeper's decisions; empty without a kept state).
MergeResult frame_scene(const train::Prediction& prediction, const std::vector<std::string>& categories,
                        const std::vector<std::optional<Eigen::Vector3d>>& positions, const std::vector<PropAt>& props,
                        const std::optional<KeptState>& kept, const SceneOptions& scene_options = {},
                        const MergeOptions& merge_options = {});

// ---- (d) problem and plan ----

struct TaskProblem {
  std::string goal;       // the goal, PDDL
  std::string text;       // the problem file's text
  pddl::Problem problem;  // parsed on affordance_domain()
  std::filesystem::path domain_file, problem_file;  // where they were written; empty when not
};

// The problem of reaching `goal_pddl` (goal_to_pddl()'s) from the scene. With write_to, domain.pddl and
// problem.pddl are written there first (a problem that does not parse stays for inspection) and the problem is
// parsed as that file; else as `source`. A parse error is pddl::ParseError.
TaskProblem task_problem(const SymbolicScene& scene, const std::string& goal_pddl, const std::string& source,
                         const std::filesystem::path& write_to = {});

// plan_problem() on the shipped domain with the files task_problem() wrote (Fast Downward reads those).
PlanningResult plan_task(const TaskProblem& task, const PlannerOptions& options);

// ---- (e) execution ----

// "sim": a SimulatedArm; "trajectory": a TrajectoryWriter to trajectory_file; both at the arm's ready pose.
// Another mode is std::invalid_argument.
std::unique_ptr<ArmDriver> make_driver(const std::string& mode, const ActConfig& config,
                                       const std::filesystem::path& trajectory_file);

// execute_plan() from the arm's ready pose, the targets from the frame's geometry (driver nullptr: plans only).
PlanExecution execute_task_plan(const pddl::Plan& plan, const SymbolicScene& scene, const FrameGeometry& geometry,
                                const ActConfig& config, ArmDriver* driver);

// The TCP's positions (base frame) along the executed steps' paths.
std::vector<Eigen::Vector3d> tcp_path(const PlanExecution& run, const ArmModel& arm);

// ---- (f) the kept state ----

struct ExecutedState {
  KeptState kept;
  size_t steps = 0;        // the plan's steps whose effects it holds
  bool whole_plan = true;  // the plan's terminal state: every step ran, or nothing was run (run == nullptr)
};

// What to keep after the plan: with no execution (run nullptr) or one that ran every step, the plan's terminal
// state (keep_state(), positions from run->moved); when execution stopped, the state after the steps the driver
// completed (run->executed): their effects replayed on the problem by the validator, and the objects those steps
// let go of where they were let go of. A stop while the motions were planned, before the driver moved, keeps the
// scene's state as it was.
ExecutedState keep_executed_state(const SymbolicScene& scene, const TaskProblem& task, const PlanningResult& planned,
                                  const PlanExecution* run);

}  // namespace affctx::arm
