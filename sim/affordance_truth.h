// The affordance ground truth of an object placed in the world, from its parts' signed distances: which
// affordance a world point on the object's surface carries, and each affordance region as 3D surface points
// with its centroid and bounding box. The labels are the renderer's: the part nearest the point decides, and a
// container's wall labels its outside and its inside apart (part_label_at).
#pragma once

#include <vector>

#include "sim/tool_model.h"

namespace affctx::sim {

// Signed distance (m, negative inside) of a world point to the object (the minimum over its parts).
double object_distance(const ToolModel& model, const Pose& world_from_object, const Vec3& p_world);

// The label id (1..7) of the surface at p_world when it lies within `tolerance` (m) of the object's surface, else
// 0 (also for a prop's parts, which carry none).
int affordance_at(const ToolModel& model, const Pose& world_from_object, const Vec3& p_world, double tolerance);

struct AffordanceRegion {
  int affordance = 0;          // label id 1..7
  std::vector<Vec3> points;    // world, on the object's outer surface, about `spacing` apart
  Vec3 centroid = Vec3::Zero();
  Vec3 aabb_min = Vec3::Zero(), aabb_max = Vec3::Zero();
};

// The object's surface sampled about every `spacing` metres (grid points near each part's surface pulled onto
// it, kept where no other part covers them), grouped by label; one region per affordance present, in label
// order. Parts without an affordance (props) give none.
std::vector<AffordanceRegion> affordance_regions(const ToolModel& model, const Pose& world_from_object,
                                                 double spacing = 0.003);

}  // namespace affctx::sim
