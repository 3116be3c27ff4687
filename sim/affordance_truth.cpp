#include "sim/affordance_truth.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace affctx::sim {

double object_distance(const ToolModel& model, const Pose& world_from_object, const Vec3& p_world) {
  return tool_sdf(model, world_from_object.inverse() * p_world);
}

int affordance_at(const ToolModel& model, const Pose& world_from_object, const Vec3& p_world, double tolerance) {
  const Vec3 p = world_from_object.inverse() * p_world;
  int nearest = -1;
  const double d = tool_sdf(model, p, &nearest);
  if (nearest < 0 || std::abs(d) > tolerance) return 0;
  return part_label_at(model.parts[nearest], p, nullptr);
}

std::vector<AffordanceRegion> affordance_regions(const ToolModel& model, const Pose& world_from_object,
                                                 double spacing) {
  std::map<int, AffordanceRegion> regions;
  for (const ToolPart& part : model.parts) {
    if (part.affordance == 0 && part.outside_affordance == 0) continue;
    Vec3 lo, hi;
    for (int k = 0; k < 3; ++k) {
      hi[k] = support(part.shape, Vec3::Unit(k)) + spacing;
      lo[k] = -support(part.shape, -Vec3::Unit(k)) - spacing;
    }
    const Eigen::Vector3i n = ((hi - lo) / spacing).array().ceil().cast<int>();
    // A grid point within half a cell's diagonal of the surface has a surface point in its cell.
    const double near = spacing * 0.87;
    for (int i = 0; i <= n.x(); ++i)
      for (int j = 0; j <= n.y(); ++j)
        for (int k = 0; k <= n.z(); ++k) {
          Vec3 p = lo + spacing * Vec3(i, j, k);
          if (std::abs(sdf(part.shape, p)) > near) continue;
          for (int it = 0; it < 4; ++it) p -= sdf(part.shape, p) * sdf_gradient(part.shape, p).normalized();
          if (std::abs(sdf(part.shape, p)) > 1e-5) continue;
          const Vec3 p_object = part.pose * p;
          if (tool_sdf(model, p_object) < -1e-5) continue;  // inside another part: not on the outer surface
          const int label = part_label_at(part, p_object, nullptr);
          if (label == 0) continue;
          regions[label].points.push_back(world_from_object * p_object);
        }
  }
  std::vector<AffordanceRegion> out;
  for (auto& [label, region] : regions) {
    region.affordance = label;
    region.aabb_min = region.aabb_max = region.points.front();
    Vec3 sum = Vec3::Zero();
    for (const Vec3& p : region.points) {
      sum += p;
      region.aabb_min = region.aabb_min.cwiseMin(p);
      region.aabb_max = region.aabb_max.cwiseMax(p);
    }
    region.centroid = sum / static_cast<double>(region.points.size());
    out.push_back(std::move(region));
  }
  return out;
}

}  // namespace affctx::sim
