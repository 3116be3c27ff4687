#include "robot/camera.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "core/pose.h"
#include "core/yaml_fields.h"

namespace affctx::arm {

Camera Camera::resized(int new_width, int new_height) const {
  if (new_width <= 0 || new_height <= 0)
    throw std::invalid_argument("Camera::resized: size " + std::to_string(new_width) + "x" +
                                std::to_string(new_height) + " is not positive");
  Camera out = *this;
  if (new_width == intrinsics.width && new_height == intrinsics.height) return out;  // exactly itself
  out.intrinsics = intrinsics.resized(new_width, new_height);
  return out;
}

Eigen::Vector3d Camera::back_project(double u, double v, double z_mm) const {
  const double z = z_mm / 1000.0;
  return {(u - intrinsics.cx) * z / intrinsics.fx, (v - intrinsics.cy) * z / intrinsics.fy, z};
}

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& p) const {
  if (!(p.z() > 0)) return std::nullopt;
  return Eigen::Vector2d(intrinsics.fx * p.x() / p.z() + intrinsics.cx, intrinsics.fy * p.y() / p.z() + intrinsics.cy);
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d sight = target - eye;
  if (sight.norm() < 1e-9) throw std::invalid_argument("look_at: eye and target are the same point");
  const Eigen::Vector3d z = sight.normalized();
  const Eigen::Vector3d right = z.cross(up);
  // Below about 0.6 degrees between the line of sight and `up` the image's roll is numerically arbitrary.
  if (up.norm() < 1e-9 || right.norm() < 1e-2 * up.norm())
    throw std::invalid_argument("look_at: the line of sight is parallel to up; give another up direction");
  const Eigen::Vector3d x = right.normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = z.cross(x);  // down the image
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

Eigen::Isometry3d default_base_from_camera() {
  const double elevation = kDefaultElevationDeg * M_PI / 180;
  const Eigen::Vector3d target(kDefaultLookAtX, 0, 0);
  const Eigen::Vector3d eye = target + kDefaultDistance * Eigen::Vector3d(std::cos(elevation), 0, std::sin(elevation));
  return look_at(eye, target);
}

namespace {

// The camera section's keys as a reader finds them in the file: "camera.<key>".
std::string camera_key(const std::string& key) { return key.empty() ? "camera" : "camera." + key; }

[[noreturn]] void fail(const std::string& where, const std::string& key, const YAML::Node& node,
                       const std::string& message) {
  yaml_fields::fail(where, camera_key(key), node, message);
}

void check_map(const YAML::Node& node, const std::string& where, const std::string& key,
               const std::set<std::string>& allowed) {
  if (!node.IsMap()) fail(where, key, node, "expected a map of keys");
  yaml_fields::reject_unknown_keys(node, allowed, where, camera_key(key));
}

double camera_number(const YAML::Node& node, const std::string& where, const std::string& key) {
  return yaml_fields::number(node, where, camera_key(key));
}

int positive_int(const YAML::Node& node, const std::string& where, const std::string& key) {
  const double value = camera_number(node, where, key);
  if (value <= 0 || value != std::floor(value) || value > 1e6)
    fail(where, key, node, "expected a positive whole number of pixels, got " + node.Scalar());
  return static_cast<int>(value);
}

Eigen::Vector3d vector3(const YAML::Node& node, const std::string& where, const std::string& key) {
  return yaml_fields::vector3(node, where, camera_key(key));
}

Eigen::Isometry3d parse_pose(const YAML::Node& node, const std::string& where) {
  const std::string key = "base_from_camera";
  check_map(node, where, key, {"translation", "rotation_rpy", "matrix", "eye", "target", "up"});
  const bool has_matrix = bool(node["matrix"]);
  const bool has_look_at = node["eye"] || node["target"] || node["up"];
  const bool has_rpy = node["translation"] || node["rotation_rpy"];
  if (has_matrix + has_look_at + has_rpy != 1)
    fail(where, key, node, "give exactly one of {translation, rotation_rpy}, {matrix} or {eye, target[, up]}");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  if (has_rpy) {
    if (node["translation"]) pose.translation() = vector3(node["translation"], where, key + ".translation");
    if (node["rotation_rpy"]) {
      const Eigen::Vector3d rpy = vector3(node["rotation_rpy"], where, key + ".rotation_rpy");
      pose.linear() = rotation_from_rpy(rpy[0], rpy[1], rpy[2]);
    }
    return pose;
  }
  if (has_look_at) {
    if (!node["eye"] || !node["target"]) fail(where, key, node, "a look-at needs both eye and target");
    const Eigen::Vector3d eye = vector3(node["eye"], where, key + ".eye");
    const Eigen::Vector3d target = vector3(node["target"], where, key + ".target");
    const Eigen::Vector3d up = node["up"] ? vector3(node["up"], where, key + ".up") : Eigen::Vector3d::UnitZ();
    try {
      return look_at(eye, target, up);
    } catch (const std::invalid_argument& e) {
      fail(where, key, node, std::string(e.what()).substr(std::string("look_at: ").size()));
    }
  }
  const YAML::Node m = node["matrix"];
  const std::string mkey = key + ".matrix";
  if (!m.IsSequence() || m.size() != 4) fail(where, mkey, m, "expected 4 rows of 4 numbers");
  Eigen::Matrix4d matrix;
  for (int r = 0; r < 4; ++r) {
    if (!m[r].IsSequence() || m[r].size() != 4) fail(where, mkey, m[r], "expected 4 rows of 4 numbers");
    for (int c = 0; c < 4; ++c)
      matrix(r, c) = camera_number(m[r][c], where, mkey + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
  }
  try {
    pose = rigid_pose_from_matrix(matrix, mkey);
  } catch (const std::invalid_argument& e) {
    fail(where, mkey, m, std::string(e.what()).substr(mkey.size() + 2));
  }
  return pose;
}

}  // namespace

Camera parse_camera(const YAML::Node& node, const std::string& where) {
  Camera camera;
  if (!node.IsDefined() || node.IsNull()) return camera;
  check_map(node, where, "", {"width", "height", "fx", "fy", "cx", "cy", "base_from_camera"});
  const int width = node["width"] ? positive_int(node["width"], where, "width") : 640;
  const int height = node["height"] ? positive_int(node["height"], where, "height") : 480;
  camera = camera.resized(width, height);
  if (node["fx"]) camera.intrinsics.fx = camera_number(node["fx"], where, "fx");
  if (node["fy"]) camera.intrinsics.fy = camera_number(node["fy"], where, "fy");
  if (node["cx"]) camera.intrinsics.cx = camera_number(node["cx"], where, "cx");
  if (node["cy"]) camera.intrinsics.cy = camera_number(node["cy"], where, "cy");
  if (camera.intrinsics.fx <= 0) fail(where, "fx", node["fx"], "must be > 0");
  if (camera.intrinsics.fy <= 0) fail(where, "fy", node["fy"], "must be > 0");
  if (node["base_from_camera"]) camera.base_from_camera = parse_pose(node["base_from_camera"], where);
  return camera;
}

namespace {

const nlohmann::json& json_at(const nlohmann::json& j, const std::string& parent, const std::string& key) {
  if (!j.is_object() || !j.contains(key))
    throw std::invalid_argument("scene JSON: " + parent + (parent.empty() ? "" : ".") + key + ": missing");
  return j[key];
}

double json_number(const nlohmann::json& j, const std::string& parent, const std::string& key) {
  const nlohmann::json& value = json_at(j, parent, key);
  if (!value.is_number()) throw std::invalid_argument("scene JSON: " + parent + "." + key + ": expected a number");
  return value.get<double>();
}

}  // namespace

Camera camera_from_scene(const nlohmann::json& scene, const Eigen::Isometry3d& world_from_base) {
  const nlohmann::json& image = json_at(scene, "", "image");
  const nlohmann::json& cam = json_at(scene, "", "camera");
  Camera camera;
  camera.intrinsics = {json_number(cam, "camera", "fx"), json_number(cam, "camera", "fy"),
                       json_number(cam, "camera", "cx"), json_number(cam, "camera", "cy"),
                       static_cast<int>(json_number(image, "image", "width")),
                       static_cast<int>(json_number(image, "image", "height"))};
  if (camera.intrinsics.width <= 0 || camera.intrinsics.height <= 0 || camera.intrinsics.fx <= 0 || camera.intrinsics.fy <= 0)
    throw std::invalid_argument("scene JSON: image size and camera.fx, fy must be positive");
  Eigen::Isometry3d world_from_camera;
  try {
    world_from_camera = pose_from_json(json_at(cam, "camera", "world_from_camera"), "scene JSON: camera.world_from_camera");
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("scene JSON: camera.world_from_camera: ") + e.what());
  }
  camera.base_from_camera = world_from_base.inverse() * world_from_camera;
  return camera;
}

}  // namespace affctx::arm
