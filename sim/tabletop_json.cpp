#include "sim/tabletop_json.h"

#include <stdexcept>

#include "sim/affordance_truth.h"
#include "sim/scene_json.h"

namespace affctx::sim {

namespace {

using nlohmann::json;

Vec3 vec3_from(const json& j) {
  if (!j.is_array() || j.size() != 3) throw std::invalid_argument("expected [x, y, z]");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

json parts_json(const ToolModel& model, const Pose& world_from_model) {
  json parts = json::array();
  for (const ToolPart& p : model.parts) parts.push_back(tool_part_json(p, world_from_model));
  return parts;
}

ToolModel model_from_json(const json& j, const std::string& category) {
  ToolModel m;
  m.category = category;
  for (const json& p : j.at("parts")) {
    ToolPart part;
    part.name = p.at("name").get<std::string>();
    part.affordance = p.at("affordance_id").get<int>();
    const auto ranks = p.at("ranks").get<std::vector<int>>();
    if (ranks.size() != 7) throw std::invalid_argument("part '" + part.name + "': ranks must have 7 entries");
    for (int k = 0; k < 7; ++k) part.ranks[k] = static_cast<uint8_t>(ranks[k]);
    part.pose = pose_from_json(p.at("tool_from_part"));
    part.shape = shape_from_json(p.at("geometry"));
    if (p.contains("outside_affordance_id")) {
      part.outside_affordance = p.at("outside_affordance_id").get<int>();
      const auto outside = p.at("outside_ranks").get<std::vector<int>>();
      if (outside.size() != 7) throw std::invalid_argument("part '" + part.name + "': outside_ranks must have 7 entries");
      for (int k = 0; k < 7; ++k) part.outside_ranks[k] = static_cast<uint8_t>(outside[k]);
    }
    m.parts.push_back(std::move(part));
  }
  m.center_of_mass = vec3_from(j.at("center_of_mass"));
  m.mass = j.at("mass").get<double>();
  m.aabb_min = vec3_from(j.at("aabb_min"));
  m.aabb_max = vec3_from(j.at("aabb_max"));
  return m;
}

}  // namespace

json tabletop_json(const TabletopScene& scene) {
  const CameraIntrinsics& k = scene.intrinsics;
  const Pose camera_from_world = scene.world_from_camera.inverse();
  json j;
  j["format"] = "affctx-tabletop-1";
  j["seed"] = scene.seed;
  set_camera_json(j, k, scene.world_from_camera, scene.capture.depth_noise);
  json table = {{"half_size", {scene.table_half_size.x(), scene.table_half_size.y()}}};
  for (const Solid& s : scene.solids) {
    if (s.name != "table") continue;
    table["world_from_table"] = pose_to_json(s.pose);
    table["half_extents"] = vec3_to_json(s.half_extents);
  }
  j["table"] = table;

  json objects = json::array();
  for (const TabletopObject& o : scene.objects) {
    json regions = json::array();
    for (const AffordanceRegion& r : affordance_regions(o.model, o.world_from_object, 0.003))
      regions.push_back({{"affordance", affordance_names()[r.affordance]},
                         {"affordance_id", r.affordance},
                         {"points", r.points.size()},
                         {"centroid", vec3_to_json(r.centroid)},
                         {"aabb_min", vec3_to_json(r.aabb_min)},
                         {"aabb_max", vec3_to_json(r.aabb_max)}});
    objects.push_back({{"name", o.name},
                       {"instance", o.instance},
                       {"category", o.category},
                       {"unseen", o.unseen},
                       {"world_from_object", pose_to_json(o.world_from_object)},
                       {"camera_from_object", pose_to_json(camera_from_world * o.world_from_object)},
                       {"center_of_mass", vec3_to_json(o.model.center_of_mass)},
                       {"mass", o.model.mass},
                       {"aabb_min", vec3_to_json(o.model.aabb_min)},
                       {"aabb_max", vec3_to_json(o.model.aabb_max)},
                       {"parts", parts_json(o.model, o.world_from_object)},
                       {"regions", regions}});
  }
  j["objects"] = objects;
  json props = json::array();
  for (const TabletopProp& p : scene.props) {
    const ToolModel& m = p.prop.model;
    props.push_back({{"name", p.name},
                     {"instance", p.instance},
                     {"kind", p.prop.kind},
                     {"task_affordance", affordance_names()[p.prop.task_affordance]},
                     {"task_affordance_id", p.prop.task_affordance},
                     {"world_from_prop", pose_to_json(p.world_from_prop)},
                     {"target", vec3_to_json(p.target_world)},
                     {"target_prop", vec3_to_json(p.prop.target)},
                     {"center_of_mass", vec3_to_json(m.center_of_mass)},
                     {"mass", m.mass},
                     {"aabb_min", vec3_to_json(m.aabb_min)},
                     {"aabb_max", vec3_to_json(m.aabb_max)},
                     {"parts", parts_json(m, p.world_from_prop)}});
  }
  j["props"] = props;
  return j;
}

TabletopScene tabletop_from_json(const json& j) {
  TabletopScene scene;
  std::string where = "format";
  try {
    if (j.at("format").get<std::string>() != "affctx-tabletop-1")
      throw std::invalid_argument("format is '" + j.at("format").get<std::string>() + "', not affctx-tabletop-1");
    where = "seed";
    scene.seed = j.at("seed").get<uint64_t>();
    where = "camera";
    const json& cam = j.at("camera");
    scene.intrinsics.fx = cam.at("fx").get<double>();
    scene.intrinsics.fy = cam.at("fy").get<double>();
    scene.intrinsics.cx = cam.at("cx").get<double>();
    scene.intrinsics.cy = cam.at("cy").get<double>();
    scene.intrinsics.width = j.at("image").at("width").get<int>();
    scene.intrinsics.height = j.at("image").at("height").get<int>();
    scene.world_from_camera = pose_from_json(cam.at("world_from_camera"));
    where = "depth";
    scene.capture.depth_noise = j.at("depth").at("noise").get<bool>();
    where = "table";
    const json& half = j.at("table").at("half_size");
    scene.table_half_size = Vec2(half.at(0).get<double>(), half.at(1).get<double>());
    for (const json& o : j.at("objects")) {
      where = "objects[" + std::to_string(scene.objects.size()) + "]";
      TabletopObject object;
      object.name = o.at("name").get<std::string>();
      object.category = o.at("category").get<std::string>();
      object.unseen = o.at("unseen").get<bool>();
      object.instance = o.at("instance").get<int>();
      object.world_from_object = pose_from_json(o.at("world_from_object"));
      object.model = model_from_json(o, object.category);
      scene.objects.push_back(std::move(object));
    }
    for (const json& p : j.at("props")) {
      where = "props[" + std::to_string(scene.props.size()) + "]";
      TabletopProp prop;
      prop.name = p.at("name").get<std::string>();
      prop.instance = p.at("instance").get<int>();
      prop.prop.kind = p.at("kind").get<std::string>();
      prop.prop.task_affordance = p.at("task_affordance_id").get<int>();
      prop.prop.target = vec3_from(p.at("target_prop"));
      prop.prop.model = model_from_json(p, prop.prop.kind);
      prop.world_from_prop = pose_from_json(p.at("world_from_prop"));
      prop.target_world = vec3_from(p.at("target"));
      scene.props.push_back(std::move(prop));
    }
  } catch (const json::exception& e) {
    throw std::invalid_argument("tabletop JSON: " + where + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("tabletop JSON: " + where + ": " + e.what());
  }
  return scene;
}

}  // namespace affctx::sim
