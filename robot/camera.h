// The arm's view of the depth camera: pinhole intrinsics at one image size, and where the camera sits relative to
// the robot's base (eye-to-hand). Pixel (u, v) is the integer column and row, its centre the point (u, v) (as in
// datasets::CameraIntrinsics); depth is the camera's z in millimetres, not the length of the ray. The camera frame
// is OpenCV's (x right, y down, z forward); the base frame has z up; both in metres.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "core/rotation.h"
#include "core/camera_intrinsics.h"

namespace YAML {
class Node;
}

namespace affctx::arm {

// The default eye-to-hand pose (parse_camera without base_from_camera): the camera across the table from the arm,
// looking back at the workspace point (0.5, 0, 0) of the base frame (half a metre in front of the base, on the
// table top z = 0) from 0.75 m away and 50 degrees above the table, level (no roll): eye (0.982, 0, 0.575).
constexpr double kDefaultLookAtX = 0.5;
constexpr double kDefaultDistance = 0.75;
constexpr double kDefaultElevationDeg = 50;

// The default pose above (kDefault*).
Eigen::Isometry3d default_base_from_camera();

// A pinhole camera at width x height with its pose in the base frame. Requires fx, fy > 0 and a positive size;
// guarantees back_project and project are inverse to each other for points in front of the camera.
struct Camera {
  CameraIntrinsics intrinsics;  // Kinect v1 at 640x480 by default; its width and height are the image size
  Eigen::Isometry3d base_from_camera = default_base_from_camera();

  // The same camera at another image size: focal lengths and centre scale with the image, the centre of the
  // image staying the centre ((cx + 0.5) * s - 0.5, as sim::CameraIntrinsics::resized); at its own size, itself.
  Camera resized(int new_width, int new_height) const;

  // Pixel (u, v) with depth z_mm (camera z) -> the point in the camera frame, metres.
  Eigen::Vector3d back_project(double u, double v, double z_mm) const;
  // The same point in the base frame.
  Eigen::Vector3d back_project_to_base(double u, double v, double z_mm) const {
    return base_from_camera * back_project(u, v, z_mm);
  }
  // A camera-frame point (metres) -> pixel (u, v); nothing for a point at or behind the camera (z <= 0).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_camera) const;
  std::optional<Eigen::Vector2d> project_from_base(const Eigen::Vector3d& p_base) const {
    return project(base_from_camera.inverse() * p_base);
  }
};

// The camera at `eye` looking at `target` (base frame), its image's up side towards `up` (its y axis, which points
// down the image, is as close to -up as the view allows). Throws std::invalid_argument when eye == target or the
// line of sight is parallel to `up`.
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

// A YAML `camera:` section; every key is optional:
//   width, height              image size (640 x 480)
//   fx, fy, cx, cy             pixels at width x height (missing ones: the Kinect's at 640x480, scaled to the size)
//   base_from_camera           one of
//       {translation: [x, y, z], rotation_rpy: [r, p, y]}   metres, radians (either may be left out: 0)
//       {matrix: [[4 numbers] x 4]}                       row-major; the rotation must be orthonormal (1e-3)
//       {eye: [x, y, z], target: [x, y, z], up: [x, y, z]} a look-at (up defaults to [0, 0, 1])
//     default: default_base_from_camera().
// A null node gives all defaults. Unknown keys, wrong shapes and impossible values throw std::invalid_argument
// "<where>: camera.<key>: <what is wrong>" (with the YAML line where known).
Camera parse_camera(const YAML::Node& node, const std::string& where);

// The camera of a rendered frame's scene JSON (sim/scene_json.h: image.{width, height}, camera.{fx, fy, cx, cy,
// world_from_camera}), placed in a base frame given by world_from_base (identity: the base frame is the world's,
// z up, table top z = 0). Throws std::invalid_argument naming the missing or malformed key.
Camera camera_from_scene(const nlohmann::json& scene, const Eigen::Isometry3d& world_from_base);

}  // namespace affctx::arm
