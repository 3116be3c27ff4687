// The metric truth of a rendered frame (the 3D synthetic world's <stem>_scene.json, sim/scene_json.h) in the arm's
// base frame: each part of the tool with its affordance and solid, so that targets computed from a prediction can
// be checked against where the parts really are.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "sim/shape.h"

namespace affctx::arm {

struct TruePart {
  std::string name;
  int affordance = 0;  // label id 1..7
  sim::Shape shape;    // in the part's own frame
  Eigen::Isometry3d base_from_part = Eigen::Isometry3d::Identity();

  // Signed distance of a base-frame point from the part's surface (m; negative inside).
  double distance(const Eigen::Vector3d& p_base) const;
  // The centre of the part's bounding box (its own frame, from the support function), in the base frame.
  Eigen::Vector3d centre() const;
  // The highest point's base z.
  double top_z() const;
};

// The first tool's parts. world_from_base places the base in the scene's world. Throws std::invalid_argument
// naming the missing key.
std::vector<TruePart> true_parts(const nlohmann::json& scene, const Eigen::Isometry3d& world_from_base);

}  // namespace affctx::arm
