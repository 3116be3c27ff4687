// The ground truth of a table-top scene as JSON (<name>_scene.json beside its images), and back, so that the
// arm's checks read the metric truth the renderer used.
//
//   format: "affctx-tabletop-1"; units: lengths in metres, angles in radians, depth PNG in millimetres; seed
//   image {width, height}
//   camera {fx, fy, cx, cy, model: "pinhole", pixel_centre: "integer", world_from_camera: 4x4 row-major
//           (OpenCV camera axes), camera_from_world: 4x4, projector_offset: [0.075, 0, 0] (camera frame)}
//   depth {value: "camera z in mm, 0 = missing", noise: bool}
//   world {up: [0, 0, 1], table_top_z: 0}
//   table {half_size: [x, y] (the area objects rest in, centred on the origin), world_from_table: 4x4,
//          half_extents: the table's box}
//   objects [{name, instance, category, unseen, world_from_object: 4x4, camera_from_object: 4x4, center_of_mass,
//             mass, aabb_min, aabb_max (object frame), parts [as sim/scene_json.h's tools' parts],
//             regions [{affordance, affordance_id, points (count, 3 mm apart), centroid, aabb_min, aabb_max
//                       (world)}]}]
//   props [{name, instance, kind, task_affordance, task_affordance_id, world_from_prop: 4x4,
//           target: world point, target_prop: prop frame, aabb_min, aabb_max, parts [as objects' parts,
//           affordance "background", id 0]}]
// The instance map's value k is the object (or prop) whose "instance" is k; 0 is the table and background.
#pragma once

#include <nlohmann/json.hpp>

#include "sim/tabletop.h"

namespace affctx::sim {

nlohmann::json tabletop_json(const TabletopScene& scene);

// The scene's ground truth back from tabletop_json's output: seed, intrinsics, world_from_camera, table size,
// depth noise, objects and props with their parts' geometry, poses and affordances (no materials, solids or
// lights: enough for affordance_at and the targets, not to render again). Throws std::invalid_argument naming
// the missing or malformed key.
TabletopScene tabletop_from_json(const nlohmann::json& j);

}  // namespace affctx::sim
