// The paper's action primitives as TCP waypoints for a Cartesian path (robot/trajectory.h): pick, place_in,
// place_on, pound, cut and scoop. Each is the sequence a person would script (above, descend, close, lift, ...),
// with labels that name every segment in trajectories and failures.
//
// For the tool tasks the tool's functional point (the pound region's centre, the cutting edge's midpoint, the scoop
// region's centre), not the gripper, is brought to the target: the grasp fixes the point in the TCP frame
// (tcp_from_point = base_from_tcp_at_grasp^-1 * point), the tool is carried rigidly at the grasp's orientation, and
// each contact waypoint puts the TCP at target - R_grasp * tcp_from_point. A Primitive lists those contact
// waypoints and the point it brings, so a caller (and the tests) can check on an executed arm where the point went.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "robot/trajectory.h"

namespace affctx::arm {

struct PrimitiveOptions {
  double approach_height = 0.10;  // m: above a grasp or place point before descending onto it
  double lift_height = 0.15;      // m: lifted this far above the grasp point after closing
  double strike_height = 0.08;    // m: pound's functional point above the target between strikes
  int strikes = 3;
  double slice_length = 0.08;     // m: each cut stroke moves the edge's midpoint this far along the edge
  int slices = 3;
  double tool_clearance = 0.05;   // m: a cut's or scoop's functional point above its target before going down
  double scoop_depth = 0.02;      // m: how far the scoop point goes below the beans' surface
  double scoop_drag = 0.05;       // m: how far it drags through them (along the tool axis, away from the hand)
  // pound, cut, scoop: the tool is in the hand already (a plan's pick came first), so they start with the gripper
  // closed at the grasp and have no grasp waypoints of their own.
  bool tool_in_hand = false;
};

struct Contact {
  size_t waypoint = 0;        // index into Primitive::waypoints
  Eigen::Vector3d target;     // where the point must be when the TCP reaches that waypoint (base frame)
};

struct Primitive {
  std::string name;                 // "pick", "place_in", ...
  std::vector<Waypoint> waypoints;  // in order, from wherever the arm is
  Eigen::Vector3d tcp_from_point = Eigen::Vector3d::Zero();  // the point brought to the targets, in the TCP frame
  std::vector<Contact> contacts;
  GripperState gripper_at_start = GripperState::open;  // closed for the places: the object is already held
};

// The same grasp with the gripper turned half a turn about its approach axis (the fingers are symmetric): other
// joint angles for it and for whatever it carries, where the first runs into a joint limit.
Eigen::Isometry3d half_turned(const Eigen::Isometry3d& base_from_tcp);

// approach_height straight above the grasp (the base's +z: the paper's grasps come from above), descend, close,
// lift by lift_height. The point is the TCP itself; the contact is the grasp.
Primitive pick(const Eigen::Isometry3d& base_from_tcp_grasp, const PrimitiveOptions& options = {});

// Carry the held object (at the TCP orientation `carry`, e.g. the grasp's) so that `tcp_from_point` (the held
// object's reference point in the TCP frame: its bottom centre for a cuboid held from above) comes above the place
// point, descend onto it, open, retreat upwards. place_in and place_on differ in name only: the place point
// (robot/affordance_geometry.h: place_target) already says rim or surface.
Primitive place_in(const Eigen::Isometry3d& carry, const Eigen::Vector3d& place_point,
                   const Eigen::Vector3d& tcp_from_point = Eigen::Vector3d::Zero(), const PrimitiveOptions& options = {});
Primitive place_on(const Eigen::Isometry3d& carry, const Eigen::Vector3d& place_point,
                   const Eigen::Vector3d& tcp_from_point = Eigen::Vector3d::Zero(), const PrimitiveOptions& options = {});

// Pick the tool at the grasp, bring the pound point above the target, strike it `strikes` times (the pound point
// onto the target, back up), lift.
Primitive pound(const Eigen::Isometry3d& base_from_tcp_grasp, const Eigen::Vector3d& pound_point,
                const Eigen::Vector3d& target, const PrimitiveOptions& options = {});

// Pick the knife at the grasp; `slices` strokes, each: the edge's midpoint above the stroke's start, down to it,
// along the edge direction through the target to the stroke's end, up. Strokes go back and forth. edge_direction:
// the cut edge's direction (unit, base frame); only its horizontal part is used.
Primitive cut(const Eigen::Isometry3d& base_from_tcp_grasp, const Eigen::Vector3d& edge_midpoint,
              const Eigen::Vector3d& edge_direction, const Eigen::Vector3d& target, const PrimitiveOptions& options = {});

// Pick the scoop at the grasp; its scoop point above the source, down into it by scoop_depth, drag, lift, above
// the destination, down to it (the contact), lift.
Primitive scoop(const Eigen::Isometry3d& base_from_tcp_grasp, const Eigen::Vector3d& scoop_point,
                const Eigen::Vector3d& source, const Eigen::Vector3d& destination, const PrimitiveOptions& options = {});

}  // namespace affctx::arm
