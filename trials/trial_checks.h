// The manipulation trials' success checks, judged from a table-top scene's ground truth (sim/tabletop.h), never
// from a prediction: where each object and its affordance regions really are, against what the simulated arm did.
// Everything here is in the arm's base frame (the world placed by act.world_from_base).
//   grasp     the fingers close on the true grasp (or wrap-grasp) region, within 20 degrees of across the handle,
//             and the jaws span it
//   place     the released object's centre lies over the true contain / support region, at the right height
//   pound     the true pound region strikes the peg's top
//   cut       the true cut region crosses the string
//   scoop     the true scoop region passes through the beans
//   collide   the gripper (two coarse boxes) or the held object below the table top, or either inside another
//             object's box (its model's bounding box in its own frame)
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "layers/boxes.h"
#include "sim/tabletop.h"
#include "model/predictor.h"

namespace affctx::arm {

// An object of the scene as the checks see it: its model, its pose in the base frame, and its affordance regions
// as surface points in its own frame (sim::affordance_regions), grouped by label id.
struct TrueObject {
  std::string name;      // "knife_1", "peg_1"
  std::string category;  // "knife", "peg"
  int instance = 0;      // its value in the frame's instance map
  bool prop = false;
  const sim::ToolModel* model = nullptr;  // owned by the scene
  Eigen::Isometry3d base_from_object = Eigen::Isometry3d::Identity();
  std::vector<std::vector<Eigen::Vector3d>> region_points;  // [label id] object-frame points, empty when absent
  Eigen::Vector3d prop_target = Eigen::Vector3d::Zero();    // props: the task point, base frame

  bool has(int affordance) const;
  // The region's points at another pose of the object (base_from_object by default).
  std::vector<Eigen::Vector3d> region(int affordance, const std::optional<Eigen::Isometry3d>& pose = {}) const;
  // The object's bounding box (its model's) at a pose: the eight corners' axis-aligned box in the base frame.
  Eigen::AlignedBox3d box(const std::optional<Eigen::Isometry3d>& pose = {}) const;
  // Its bounding box's centre, in the base frame, at a pose.
  Eigen::Vector3d centre(const std::optional<Eigen::Isometry3d>& pose = {}) const;
};

// Every object and prop of the scene, regions sampled every `spacing` metres.
std::vector<TrueObject> true_objects(const sim::TabletopScene& scene, const Eigen::Isometry3d& world_from_base,
                                     double spacing = 0.004);
// Each instance's tight box in an instance map (CV_8U, 0 none), by instance value, in one pass; an instance the
// frame does not show has none.
std::map<int, cv::Rect> instance_boxes(const cv::Mat& instance);
// A pixel rectangle as a box with inclusive corners (layers/boxes.h).
Box corner_box(const cv::Rect& r);

// The scene's truth as a perfect detector gives it: one detection per visible object (its box the tight box of its
// instance pixels, its affordances counted on the true label map over those pixels), and each one's category.
train::Prediction truth_prediction(const sim::TabletopScene& scene, const sim::TabletopFrame& frame,
                                   std::vector<std::string>* categories = nullptr);

struct CheckOptions {
  double on_region = 0.01;       // m: the closing point's largest distance across the approach from the region
  double max_angle_deg = 20;     // the closing direction's largest angle from across the handle
  double max_opening = 0.08;     // m: the Franka hand's widest
  double place_horizontal = 0.015;  // m: the centre's largest horizontal distance from the region's points
  double place_above = 0.06;     // m: how far above the region's top a released object may be (it falls gently)
  double place_below = 0.01;     // m: how far into the region's surface its bottom may be
  double strike = 0.015;         // m: the pound region's largest distance from the peg's top at a strike
  double cut = 0.01;             // m: the cut region's largest distance from the string's axis
  double table_clearance = 0.005;  // m: how far below the table top a finger or the held object may go
};

struct Check {
  bool ok = false;
  std::string kind;     // "" when ok, else a short failure kind: "grasp-off-region", "grasp-angle", ...
  std::string message;  // the measurement
};

// A grasp closing with the TCP at base_from_tcp (z the approach, y the closing direction) on `object`'s region
// of `affordance` (grasp or wrap-grasp): the closing point lies within on_region of the region across the approach,
// and the object's surface points in the volume the fingers sweep (2 cm along the pads, the opening across, from
// 1 cm beyond the tips to 4.5 cm up) are mostly the region's ("grasp-off-region" otherwise); the fingers close
// within max_angle_deg of across an elongated region's axis near the point ("grasp-angle"); the region's
// cross-section under the fingers is at most max_opening wide ("grasp-jaws").
Check check_grasp(const TrueObject& object, int affordance, const Eigen::Isometry3d& base_from_tcp,
                  const CheckOptions& options = {});

// A released object whose bottom centre is at `bottom` and centre at `centre` (base frame), on `target`'s region
// of `affordance` (contain or support): the centre horizontally within place_horizontal of a region point, the
// bottom between the region's top near there (less place_below) and place_above over it; a container's region
// reaches down to its inner floor, so anything between its floor and its rim is in.
Check check_place(const TrueObject& target, int affordance, const Eigen::Vector3d& bottom,
                  const Eigen::Vector3d& centre, const CheckOptions& options = {});

// The tool's region of `affordance` at each of the given poses of the tool (the executed samples while it was
// held) against a prop: pound (the peg's top), cut (the string's segment), scoop (inside the heap's box).
Check check_tool_use(const TrueObject& tool, int affordance, const std::vector<Eigen::Isometry3d>& tool_poses,
                     const TrueObject& prop, const CheckOptions& options = {});

// One executed sample for the collision check: the TCP, its gripper's opening, the held object's pose.
struct SweptSample {
  Eigen::Isometry3d base_from_tcp = Eigen::Isometry3d::Identity();
  bool closed = false;
  int held = -1;  // index into the objects, -1: nothing (or the paper's cuboid, `cuboid` true)
  Eigen::Isometry3d base_from_held = Eigen::Isometry3d::Identity();
  std::string label;  // the segment's label, for the message
};
// The first collision along the samples: a point of the gripper's boxes or of the held object's surface below the
// table top, or inside the box (in its own frame) of an object other than the held one and those in `allowed`
// (what the task touches: the grasped object, the container, the prop).
Check check_collisions(const std::vector<SweptSample>& samples, const std::vector<TrueObject>& objects,
                       const std::vector<int>& allowed, const CheckOptions& options = {});

// The instance (an object's, 0: none) most of the detection's pixels of `affordance` (-1: of any affordance)
// inside its box lie on, and the fraction of them that do.
int detection_instance(const train::Prediction& prediction, int detection, int affordance, const cv::Mat& instance,
                       double* fraction = nullptr);

}  // namespace affctx::arm
