// The ground truth of a rendered frame as JSON (`<stem>_scene.json` beside the UMD files; the loader ignores
// it), for checks that need the metric scene: back-projection, grasp geometry, resting poses.
//
//   format: "affctx-scene-1"; units: lengths in metres, angles in radians, depth PNG in millimetres
//   image {width, height}
//   camera {fx, fy, cx, cy, model: "pinhole", pixel_centre: "integer",
//           world_from_camera: 4x4 row-major (OpenCV camera axes: x right, y down, z forward),
//           camera_from_world: 4x4, projector_offset: [0.075, 0, 0] (camera frame)}
//   depth {value: "camera z in mm, 0 = missing", noise: bool}
//   world {up: [0, 0, 1], table_top_z: 0}
//   support {kind: box|plate|table, height: z of the surface the tool rests on, world_from_support: 4x4 (at this
//            frame), size}
//   tools [{name, category, world_from_tool: 4x4, camera_from_tool: 4x4, center_of_mass: tool frame, mass,
//           aabb_min, aabb_max (tool frame), resting_on_z: support height,
//           parts [{name, affordance, affordance_id, ranks[7], outside_affordance (containers), tool_from_part: 4x4,
//                   world_from_part: 4x4, geometry: {shape, parameters..., sdf_exact}}]}]
//   solids [{name, kind, world_from_solid: 4x4, size}], light {position, ambient}, frame {index, frames, yaw}
// A point X_part of a part's geometry is X_world = world_from_part * X_part; pixel (u, v) with depth z mm is the
// camera point ((u - cx) z / fx, (v - cy) z / fy, z) / 1000.
#pragma once

#include <nlohmann/json.hpp>

#include "core/pose.h"
#include "sim/scene.h"

namespace affctx::sim {

nlohmann::json frame_json(const Scene& scene, const FrameState& state, int frames);

// The keys both scene JSONs (a turntable frame's and a table-top's) share, set on `j`: units, image, camera
// (pinhole intrinsics, world_from_camera and its inverse, the projector offset), depth and world.
void set_camera_json(nlohmann::json& j, const CameraIntrinsics& k, const Pose& world_from_camera, bool depth_noise);

// One part as the tools' "parts" entries above: name, affordance (and outside_affordance), ranks, tool_from_part,
// world_from_part, geometry.
nlohmann::json tool_part_json(const ToolPart& part, const Pose& world_from_tool);

// Points and poses are written by core/pose.h (vec3_to_json, pose_to_json).

}  // namespace affctx::sim
