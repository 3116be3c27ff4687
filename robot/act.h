// One frame to one arm motion, the chain of `affctx act`: choose the detection that carries the task's
// affordance, compute its geometry and the paper's target (robot/affordance_geometry.h), build the action primitive
// (robot/primitives.h), and plan its Cartesian path with IK (robot/trajectory.h). Executing the plan is the caller's
// (any ArmDriver). Every way the chain can stop is an outcome with its stage and a message, never an exception:
//   perception  no detection with enough pixels of the affordances the task needs
//   geometry    a target that cannot be computed (too few points with depth, no axis, ...)
//   plan        a waypoint IK cannot reach, a joint flip along a segment
// The config file (configs/arm/panda.yaml) holds the `arm:`, `camera:` and `act:` sections.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "robot/affordance_geometry.h"
#include "robot/arm_model.h"
#include "robot/camera.h"
#include "robot/primitives.h"
#include "robot/trajectory.h"
#include "model/predictor.h"

namespace affctx::arm {

// kWrapGrasp: a pick at the wrap-grasp region (a mug's or a bottle's body held around), as kGrasp at a handle.
enum class Task { kGrasp, kWrapGrasp, kContain, kSupport, kPound, kCut, kScoop };
// "grasp" | "wrap-grasp" | "contain" | "support" | "pound" | "cut" | "scoop"
Task parse_task(const std::string& name);
const char* task_name(Task task);
bool task_needs_target(Task task);  // pound, cut, scoop: the peg, the string, the beans
// The affordance ids a task needs on its object, the one it acts on first (the grasp of a tool task, then its
// functional part: {grasp, pound}).
std::vector<int> needed_affordances(Task task);

struct ActOptions {
  int min_pixels = 50;  // pixels of an affordance a detection must have to be chosen for it
  // The world's frame in the base's: places the base for frames whose camera comes from a scene JSON (the 3D
  // world's table top is the world's z = 0). Default: the base 0.5 m behind the turntable's centre, facing it.
  Eigen::Isometry3d world_from_base = Eigen::Isometry3d(Eigen::Translation3d(-0.5, 0, 0));
  // The held object's reference point in the TCP frame for place_in / place_on: the paper places a small cuboid
  // (3 cm) held from above at its top, so its bottom centre is 3 cm out along the approach axis.
  Eigen::Vector3d held_point = Eigen::Vector3d(0, 0, 0.03);
  GeometryOptions geometry;
  TargetOptions targets;
  PrimitiveOptions primitives;
  CartesianPathOptions path;
};

struct ActConfig {
  ArmModel arm = panda();
  Camera camera;
  ActOptions act;
};
// Reads `arm:`, `camera:` and `act:` of a YAML file (each optional; other top-level keys are errors). act keys:
// min_pixels, world_from_base {translation, rotation_rpy}, held_point [x, y, z], place_clearance, approach_height,
// lift_height, strike_height, strikes, slice_length, slices, tool_clearance, scoop_depth, scoop_drag. Throws
// std::invalid_argument "<file>: act.<key>: ..." on an unknown key or bad value, std::runtime_error on a file
// that cannot be read.
ActConfig load_act_config(const std::filesystem::path& file);

struct ActRequest {
  Task task = Task::kGrasp;
  std::optional<Eigen::Vector3d> target;       // pound, cut: the peg's top, a point of the string; scoop: the beans
  std::optional<Eigen::Vector3d> destination;  // scoop: where the beans go (default: 15 cm beside the source in y)
};

struct ActOutcome {
  bool ok = false;
  std::string stage;    // "perception" | "geometry" | "plan" | "done"
  std::string message;  // why, when not ok
  int object = -1;      // index into the prediction's objects
  ObjectGeometry geometry;
  std::optional<GraspTarget> grasp;
  std::optional<PlaceTarget> place;
  std::optional<FunctionalPoint> functional;  // pound, scoop
  std::optional<CutEdge> edge;                // cut
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // the point the primitive brings its point to first
  Primitive primitive;  // the one planned (after plan(): the alternative that worked, when the first did not)
  // The same motion with the gripper turned half a turn about its approach axis (the fingers are symmetric, so it
  // is the same grasp): plan() tries it when the first runs into a joint limit on the way.
  std::optional<Primitive> flipped;
  PlannedPath path;
  double geometry_seconds = 0, plan_seconds = 0;
};

// The geometry of detection `object` (index into the prediction's objects): the pixels of its box in the label map,
// the depth (CV_16U mm, the label map's size) and the camera, resized to the depth's size when it differs. The
// support under it is chosen from `planes` (the frame's: frame_planes() with that camera) when given, else from the
// prediction's own planes where they are the camera's, else from planes found for this call.
ObjectGeometry detection_geometry(const train::Prediction& prediction, int object, const cv::Mat& depth_mm,
                                  const Camera& camera, const GeometryOptions& options,
                                  const datasets::PlaneCandidates* planes = nullptr);

// Perception and geometry: the detection, its geometry, the target and the primitive (stage "perception" or
// "geometry" when it stops; else ok with stage "geometry" done and no path yet). The prediction's label map and the
// depth the camera gave (CV_16U mm) must be of one size; the camera is resized to it when it differs. Several tasks
// on one frame can share `geometry_cache` (by detection index): a detection's geometry is computed once.
ActOutcome perceive(const train::Prediction& prediction, const cv::Mat& depth_mm, const Camera& camera,
                    const ActRequest& request, const ActConfig& config,
                    std::map<int, ObjectGeometry>* geometry_cache = nullptr);
// Plans a perceived outcome's primitive from q_start (where the arm is): stage "plan" when it fails, "done" else.
void plan(ActOutcome& outcome, const ActConfig& config, const Eigen::VectorXd& q_start);

// Both, q_start e.g. the arm's ready pose.
ActOutcome act_on_frame(const train::Prediction& prediction, const cv::Mat& depth_mm, const Camera& camera,
                        const ActRequest& request, const ActConfig& config, const Eigen::VectorXd& q_start);

// The JSON summary `affctx act` writes (points and poses in the base frame, IK errors, reached or why not).
nlohmann::json outcome_to_json(const ActOutcome& outcome, const train::Prediction& prediction, const ActRequest& request);

// The frame with the chosen detection, its points and axes drawn (projected with the camera): grasp point and the
// fingers' closing line, handle axis, place point, functional point, cut edge, target.
cv::Mat render_act(const cv::Mat& bgr, const train::Prediction& prediction, const ActOutcome& outcome,
                   const Camera& camera);

}  // namespace affctx::arm
