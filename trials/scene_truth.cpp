#include "trials/scene_truth.h"

#include <stdexcept>

#include "sim/scene_json.h"

namespace affctx::arm {

double TruePart::distance(const Eigen::Vector3d& p_base) const { return sim::sdf(shape, base_from_part.inverse() * p_base); }

Eigen::Vector3d TruePart::centre() const {
  Eigen::Vector3d c;
  for (int k = 0; k < 3; ++k)
    c[k] = (sim::support(shape, Eigen::Vector3d::Unit(k)) - sim::support(shape, -Eigen::Vector3d::Unit(k))) / 2;
  return base_from_part * c;
}

double TruePart::top_z() const {
  return base_from_part.translation().z() +
         sim::support(shape, base_from_part.linear().transpose() * Eigen::Vector3d::UnitZ());
}

std::vector<TruePart> true_parts(const nlohmann::json& scene, const Eigen::Isometry3d& world_from_base) {
  const Eigen::Isometry3d base_from_world = world_from_base.inverse();
  std::vector<TruePart> parts;
  try {
    for (const auto& p : scene.at("tools").at(0).at("parts"))
      parts.push_back({p.at("name").get<std::string>(), p.at("affordance_id").get<int>(),
                       sim::shape_from_json(p.at("geometry")),
                       base_from_world * pose_from_json(p.at("world_from_part"))});
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("scene JSON: ") + e.what());
  }
  return parts;
}

}  // namespace affctx::arm
