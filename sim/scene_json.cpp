#include "sim/scene_json.h"

#include <stdexcept>

#include "sim/render.h"

namespace affctx::sim {

namespace {

std::string solid_kind(Solid::Kind kind) {
  switch (kind) {
    case Solid::Kind::kPlane: return "plane";
    case Solid::Kind::kBox: return "box";
    case Solid::Kind::kCylinder: return "cylinder";
    case Solid::Kind::kSphere: return "sphere";
  }
  return "?";
}

nlohmann::json solid_size(const Solid& s) {
  switch (s.kind) {
    case Solid::Kind::kPlane: return nlohmann::json::object();
    case Solid::Kind::kBox: return {{"half_extents", vec3_to_json(s.half_extents)}};
    case Solid::Kind::kCylinder: return {{"radius", s.radius}, {"half_height", s.half_height}};
    case Solid::Kind::kSphere: return {{"radius", s.radius}};
  }
  return nlohmann::json::object();
}

}  // namespace

nlohmann::json tool_part_json(const ToolPart& p, const Pose& world_from_tool) {
  nlohmann::json part = {{"name", p.name},
                         {"affordance", affordance_names()[p.affordance]},
                         {"affordance_id", p.affordance},
                         {"ranks", std::vector<int>(p.ranks.begin(), p.ranks.end())},
                         {"tool_from_part", pose_to_json(p.pose)},
                         {"world_from_part", pose_to_json(world_from_tool * p.pose)},
                         {"geometry", shape_to_json(p.shape)}};
  if (p.outside_affordance != 0) {
    part["outside_affordance"] = affordance_names()[p.outside_affordance];
    part["outside_affordance_id"] = p.outside_affordance;
    part["outside_ranks"] = std::vector<int>(p.outside_ranks.begin(), p.outside_ranks.end());
  }
  return part;
}

void set_camera_json(nlohmann::json& j, const CameraIntrinsics& k, const Pose& world_from_camera, bool depth_noise) {
  j["units"] = {{"length", "m"}, {"angle", "rad"}, {"depth_png", "mm"}};
  j["image"] = {{"width", k.width}, {"height", k.height}};
  j["camera"] = {{"model", "pinhole"},
                 {"pixel_centre", "integer"},
                 {"fx", k.fx},
                 {"fy", k.fy},
                 {"cx", k.cx},
                 {"cy", k.cy},
                 {"world_from_camera", pose_to_json(world_from_camera)},
                 {"camera_from_world", pose_to_json(world_from_camera.inverse())},
                 {"projector_offset", {0.075, 0.0, 0.0}}};
  j["depth"] = {{"value", "camera z in mm, 0 = missing"}, {"noise", depth_noise}};
  j["world"] = {{"up", {0, 0, 1}}, {"table_top_z", 0.0}};
}

nlohmann::json frame_json(const Scene& scene, const FrameState& state, int frames) {
  using nlohmann::json;
  const CameraIntrinsics& k = scene.intrinsics;
  json j;
  j["format"] = "affctx-scene-1";
  set_camera_json(j, k, scene.world_from_camera, scene.capture.depth_noise);
  json support = {{"kind", scene.support_kind}, {"height", scene.support_height}};
  if (scene.turntable >= 0) {
    const Solid& s = scene.solids[scene.turntable];
    support["world_from_support"] = pose_to_json(state.world_from_turntable * s.pose);
    support["size"] = solid_size(s);
  }
  j["support"] = support;

  const ToolModel& tool = scene.tool;
  json parts = json::array();
  for (const ToolPart& p : tool.parts) parts.push_back(tool_part_json(p, state.world_from_tool));
  j["tools"] = json::array({{{"name", scene.tool_name},
                             {"category", tool.category},
                             {"world_from_tool", pose_to_json(state.world_from_tool)},
                             {"camera_from_tool", pose_to_json(camera_from_tool(scene, state))},
                             {"center_of_mass", vec3_to_json(tool.center_of_mass)},
                             {"mass", tool.mass},
                             {"aabb_min", vec3_to_json(tool.aabb_min)},
                             {"aabb_max", vec3_to_json(tool.aabb_max)},
                             {"resting_on_z", scene.support_height},
                             {"parts", parts}}});
  json solids = json::array();
  for (size_t i = 0; i < scene.solids.size(); ++i) {
    const Solid& s = scene.solids[i];
    const Pose pose = (static_cast<int>(i) == scene.turntable ? state.world_from_turntable : Pose::Identity()) * s.pose;
    solids.push_back({{"name", s.name}, {"kind", solid_kind(s.kind)}, {"world_from_solid", pose_to_json(pose)},
                      {"size", solid_size(s)}});
  }
  j["solids"] = solids;
  j["light"] = {{"position", vec3_to_json(scene.capture.light.position)}, {"ambient", vec3_to_json(scene.capture.light.ambient)}};
  j["frame"] = {{"index", state.frame}, {"frames", frames}, {"turntable_yaw", state.yaw}};
  return j;
}

}  // namespace affctx::sim
