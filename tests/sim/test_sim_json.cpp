// The JSON of the synthetic world: shapes (sim/shape.h), a turntable frame's ground truth (sim/scene_json.h) and
// a table-top scene's (sim/tabletop_json.h). Written then read (through text) gives back the same shapes, poses
// and scene to 1e-12, and malformed input throws std::invalid_argument naming what is wrong.
#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/affordance.h"
#include "core/pose.h"
#include "sim/affordance_truth.h"
#include "sim/render.h"
#include "sim/scene_json.h"
#include "sim/shape.h"
#include "sim/tabletop.h"
#include "sim/tabletop_json.h"
#include "sim/tool_model.h"

namespace affctx::sim {
namespace {

using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTol = 1e-12;

json through_text(const json& j) { return json::parse(j.dump()); }

void expect_vec_near(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), kTol) << what << ": " << a.transpose() << " vs " << b.transpose();
}

void expect_polygon_near(const std::vector<Vec2>& a, const std::vector<Vec2>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) expect_vec_near(a[i], b[i], what + " vertex " + std::to_string(i));
}

void expect_shape_near(const Shape& a, const Shape& b, const std::string& what) {
  ASSERT_EQ(a.kind, b.kind) << what;
  expect_vec_near(a.a, b.a, what + " a");
  expect_vec_near(a.b, b.b, what + " b");
  for (const auto& [x, y, name] : std::vector<std::tuple<double, double, std::string>>{
           {a.ra, b.ra, "ra"},
           {a.rb, b.rb, "rb"},
           {a.radius, b.radius, "radius"},
           {a.half_height, b.half_height, "half_height"},
           {a.rounding, b.rounding, "rounding"},
           {a.thickness, b.thickness, "thickness"},
           {a.bend_radius, b.bend_radius, "bend_radius"},
           {a.wall, b.wall, "wall"},
           {a.cut, b.cut, "cut"},
           {a.radius_bottom, b.radius_bottom, "radius_bottom"},
           {a.radius_top, b.radius_top, "radius_top"},
           {a.height, b.height, "height"},
           {a.floor, b.floor, "floor"},
           {a.major, b.major, "major"},
           {a.minor, b.minor, "minor"},
           {a.arc, b.arc, "arc"}})
    EXPECT_NEAR(x, y, kTol) << what << " " << name;
  expect_vec_near(a.half_extents, b.half_extents, what + " half_extents");
  expect_vec_near(a.scale, b.scale, what + " scale");
  expect_polygon_near(a.polygon, b.polygon, what + " polygon");
  ASSERT_EQ(a.holes.size(), b.holes.size()) << what;
  for (size_t h = 0; h < a.holes.size(); ++h) expect_polygon_near(a.holes[h], b.holes[h], what + " hole");
}

void expect_pose_near(const Pose& a, const Pose& b, const std::string& what) {
  EXPECT_LE((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), kTol) << what << ":\n" << a.matrix() << "\nvs\n" << b.matrix();
}

std::vector<Shape> shapes_of_every_kind() {
  return {round_cone(Vec3(-0.05, 0.001, 0.002), Vec3(0.05, 0, 0.01), 0.015, 0.008),
          capsule(Vec3(0.1, 0.2, 0.3), Vec3(-0.1, 0.05, 1.0 / 3), 0.012345678901234),
          cylinder(0.03, 0.02, 0.004),
          box(Vec3(0.04, 0.02, 0.01), 0.002),
          prism({{0, -0.01}, {0.08, -0.012}, {0.1, 0}, {0.06, 0.015}, {0, 0.01}}, 0.002),
          prism({{0, -0.03}, {0.1, 0}, {0, 0.03}}, 0.002, 0.06, {{{0.01, -0.005}, {0.03, 0}, {0.01, 0.005}}}),
          shell(0.03, 0.002, -0.01),
          shell(0.03, 0.002, -0.01, Vec3(1.4, 1, 0.9)),
          container(0.03, 0.04, 0.09, 0.004, 0.006),
          torus_arc(0.03, 0.005, kPi * 0.6)};
}

// --- shapes -------------------------------------------------------------------------------------------------

TEST(ShapeJson, RoundTripKeepsEveryParameter) {
  for (const Shape& s : shapes_of_every_kind()) {
    const json j = through_text(shape_to_json(s));
    EXPECT_EQ(j.at("shape").get<std::string>(), shape_kind_name(s.kind));
    expect_shape_near(shape_from_json(j), s, shape_kind_name(s.kind));
  }
}

TEST(ShapeJson, WritesTheParametersOfItsKindAndWhetherItsDistanceIsExact) {
  const std::vector<Shape> s = shapes_of_every_kind();
  const std::vector<bool> exact = {true, true, true, true, true, false, true, false, false, true};
  const std::vector<std::set<std::string>> keys = {
      {"a", "b", "ra", "rb"},
      {"a", "b", "ra", "rb"},
      {"radius", "half_height", "rounding"},
      {"half_extents", "rounding"},
      {"polygon", "holes", "thickness", "bend_radius"},
      {"polygon", "holes", "thickness", "bend_radius"},
      {"radius", "wall", "cut", "scale"},
      {"radius", "wall", "cut", "scale"},
      {"radius_bottom", "radius_top", "height", "wall", "floor"},
      {"major", "minor", "arc"}};
  for (size_t i = 0; i < s.size(); ++i) {
    const json j = shape_to_json(s[i]);
    const std::string what = shape_kind_name(s[i].kind) + " " + std::to_string(i);
    EXPECT_EQ(j.at("sdf_exact").get<bool>(), exact[i]) << what;
    std::set<std::string> got;
    for (const auto& item : j.items())
      if (item.key() != "shape" && item.key() != "sdf_exact") got.insert(item.key());
    EXPECT_EQ(got, keys[i]) << what;
  }
  // A bent prism without holes and a holed one without a bend are lower bounds as well.
  EXPECT_FALSE(shape_to_json(prism({{0, 0}, {1, 0}, {0, 1}}, 0.01, 0.5)).at("sdf_exact").get<bool>());
  EXPECT_FALSE(shape_to_json(prism({{0, 0}, {1, 0}, {0, 1}}, 0.01, 0, {{{0.1, 0.1}, {0.2, 0.1}, {0.1, 0.2}}}))
                   .at("sdf_exact")
                   .get<bool>());
  const json poly = shape_to_json(s[4]);
  ASSERT_EQ(poly.at("polygon").size(), 5u);
  EXPECT_EQ(poly.at("polygon")[1], json({0.08, -0.012})) << "[x, y] points";
}

void expect_invalid(const json& j, const std::vector<std::string>& words, const std::string& what) {
  try {
    shape_from_json(j);
    ADD_FAILURE() << what << ": must throw";
  } catch (const std::invalid_argument& e) {
    for (const std::string& w : words) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << what << ": " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": threw " << e.what() << ", not std::invalid_argument";
  }
}

TEST(ShapeJson, MalformedShapesNameWhatIsWrong) {
  expect_invalid(json::object(), {"'shape'"}, "no shape");
  expect_invalid(json{{"shape", 3}}, {"'shape'"}, "a shape that is not a name");
  expect_invalid(json{{"shape", "blob"}}, {"unknown shape", "blob"}, "an unknown shape");
  json c = shape_to_json(cylinder(0.03, 0.02));
  c.erase("half_height");
  expect_invalid(c, {"half_height"}, "a missing number");
  c = shape_to_json(cylinder(0.03, 0.02));
  c["radius"] = "0.03";
  expect_invalid(c, {"radius"}, "a number as a string");
  json b = shape_to_json(box(Vec3(0.04, 0.02, 0.01)));
  b["half_extents"] = {0.04, 0.02};
  expect_invalid(b, {"half_extents", "3 numbers"}, "a short vector");
  b.erase("half_extents");
  expect_invalid(b, {"half_extents"}, "a missing vector");
  json r = shape_to_json(capsule(Vec3::Zero(), Vec3(0.1, 0, 0), 0.01));
  r.erase("a");
  expect_invalid(r, {"'a'"}, "a missing end");
  r = shape_to_json(capsule(Vec3::Zero(), Vec3(0.1, 0, 0), 0.01));
  r["ra"] = 0.5;
  expect_invalid(r, {"round_cone"}, "one end sphere inside the other");
  json p = shape_to_json(prism({{0, 0}, {1, 0}, {0, 1}}, 0.01));
  p.erase("polygon");
  expect_invalid(p, {"polygon"}, "a missing polygon");
  p = shape_to_json(prism({{0, 0}, {1, 0}, {0, 1}}, 0.01));
  p["polygon"][1] = {1, 0, 0};
  expect_invalid(p, {"polygon", "2 numbers"}, "a 3D vertex");
  p["polygon"] = {{0, 0}, {1, 0}};
  expect_invalid(p, {"3 vertices"}, "two vertices");
  p["polygon"] = 7;
  expect_invalid(p, {"polygon"}, "a polygon that is not an array");
  p = shape_to_json(prism({{0, 0}, {1, 0}, {0, 1}}, 0.01));
  p["holes"] = json::array({json::array({json::array({0.1, 0.1, 0.0})})});  // one hole of one 3D vertex
  expect_invalid(p, {"holes"}, "a hole's 3D vertex");
  json sh = shape_to_json(shell(0.03, 0.002, 0));
  sh.erase("scale");
  expect_invalid(sh, {"scale"}, "a shell without its scale");
  json k = shape_to_json(container(0.03, 0.04, 0.09, 0.004, 0.006));
  k.erase("floor");
  expect_invalid(k, {"floor"}, "a container without its floor");
  json t = shape_to_json(torus_arc(0.03, 0.005, 1));
  t.erase("arc");
  expect_invalid(t, {"arc"}, "a torus without its arc");
}

// shape.h promises std::invalid_argument naming the field for every malformed value, elements of vectors too.
TEST(ShapeJson, NonNumbersInVectorsAreInvalidArguments) {
  json b = shape_to_json(box(Vec3(0.04, 0.02, 0.01)));
  b["half_extents"] = {0.04, "x", 0.01};
  expect_invalid(b, {"half_extents"}, "a vector element that is not a number");
  json p = shape_to_json(prism({{0, 0}, {1, 0}, {0, 1}}, 0.01));
  p["polygon"][2] = {0, nullptr};
  expect_invalid(p, {"polygon"}, "a vertex with a null");
}

// --- a turntable frame ------------------------------------------------------------------------------------

Scene scene_of(const std::string& category, uint64_t seed, double p_box) {
  Rng tool_rng(seed);
  const ToolModel tool = build_tool_model(category, tool_rng);
  SceneOptions options;
  options.intrinsics = CameraIntrinsics().resized(160, 120);
  options.p_box = p_box;
  options.p_plate = 0;
  Rng rng(seed + 7);
  return make_scene(tool, category + "_03", options, rng);
}

TEST(SceneJson, FrameJsonReadsBackTheFramesGroundTruth) {
  const Scene scene = scene_of("mug", 5, 1.0);
  const FrameState state = frame_state(scene, 3, 8);
  const json j = through_text(frame_json(scene, state, 8));
  EXPECT_EQ(j.at("format"), "affctx-scene-1");
  EXPECT_EQ(j.at("units").at("length"), "m");
  EXPECT_EQ(j.at("image").at("width").get<int>(), 160);
  EXPECT_EQ(j.at("image").at("height").get<int>(), 120);
  const json& cam = j.at("camera");
  EXPECT_EQ(cam.at("model"), "pinhole");
  EXPECT_EQ(cam.at("pixel_centre"), "integer");
  EXPECT_EQ(cam.at("fx").get<double>(), scene.intrinsics.fx);
  EXPECT_EQ(cam.at("fy").get<double>(), scene.intrinsics.fy);
  EXPECT_EQ(cam.at("cx").get<double>(), scene.intrinsics.cx);
  EXPECT_EQ(cam.at("cy").get<double>(), scene.intrinsics.cy);
  expect_pose_near(pose_from_json(cam.at("world_from_camera")), scene.world_from_camera, "world_from_camera");
  expect_pose_near(pose_from_json(cam.at("camera_from_world")), scene.world_from_camera.inverse(), "camera_from_world");
  EXPECT_EQ(cam.at("projector_offset"), json({0.075, 0.0, 0.0}));
  EXPECT_EQ(j.at("depth").at("noise").get<bool>(), scene.capture.depth_noise);
  EXPECT_EQ(j.at("world").at("up"), json({0, 0, 1}));

  const json& support = j.at("support");
  EXPECT_EQ(support.at("kind"), "box");
  EXPECT_NEAR(support.at("height").get<double>(), scene.support_height, kTol);
  expect_pose_near(pose_from_json(support.at("world_from_support")),
                   state.world_from_turntable * scene.solids[scene.turntable].pose, "the turned support");
  expect_vec_near(vec3_from_json(support.at("size").at("half_extents"), "size"), scene.solids[0].half_extents, "size");

  ASSERT_EQ(j.at("tools").size(), 1u);
  const json& tool = j.at("tools")[0];
  EXPECT_EQ(tool.at("name"), "mug_03");
  EXPECT_EQ(tool.at("category"), "mug");
  expect_pose_near(pose_from_json(tool.at("world_from_tool")), state.world_from_tool, "world_from_tool");
  expect_pose_near(pose_from_json(tool.at("camera_from_tool")), camera_from_tool(scene, state), "camera_from_tool");
  expect_vec_near(vec3_from_json(tool.at("center_of_mass"), "com"), scene.tool.center_of_mass, "com");
  expect_vec_near(vec3_from_json(tool.at("aabb_min"), "lo"), scene.tool.aabb_min, "aabb_min");
  expect_vec_near(vec3_from_json(tool.at("aabb_max"), "hi"), scene.tool.aabb_max, "aabb_max");
  EXPECT_NEAR(tool.at("mass").get<double>(), scene.tool.mass, kTol);
  EXPECT_NEAR(tool.at("resting_on_z").get<double>(), scene.support_height, kTol);
  const json& parts = tool.at("parts");
  ASSERT_EQ(parts.size(), scene.tool.parts.size());
  int walls = 0;
  for (size_t k = 0; k < parts.size(); ++k) {
    const ToolPart& p = scene.tool.parts[k];
    const json& q = parts[k];
    EXPECT_EQ(q.at("name"), p.name);
    EXPECT_EQ(q.at("affordance_id").get<int>(), p.affordance);
    EXPECT_EQ(q.at("affordance"), affordance_names()[p.affordance]);
    EXPECT_EQ(q.at("ranks").get<std::vector<int>>(), std::vector<int>(p.ranks.begin(), p.ranks.end()));
    expect_pose_near(pose_from_json(q.at("tool_from_part")), p.pose, p.name + " tool_from_part");
    expect_pose_near(pose_from_json(q.at("world_from_part")), state.world_from_tool * p.pose, p.name + " world_from_part");
    expect_shape_near(shape_from_json(q.at("geometry")), p.shape, p.name);
    EXPECT_EQ(q.contains("outside_affordance"), p.outside_affordance != 0) << p.name;
    if (p.outside_affordance != 0) {
      ++walls;
      EXPECT_EQ(q.at("outside_affordance"), "wrap-grasp");
      EXPECT_EQ(q.at("outside_affordance_id").get<int>(), kWrapGrasp);
      EXPECT_EQ(q.at("outside_ranks").get<std::vector<int>>(),
                std::vector<int>(p.outside_ranks.begin(), p.outside_ranks.end()));
    }
  }
  EXPECT_EQ(walls, 1) << "a mug's wall";

  const json& solids = j.at("solids");
  ASSERT_EQ(solids.size(), scene.solids.size());
  for (size_t k = 0; k < solids.size(); ++k) {
    const Solid& s = scene.solids[k];
    EXPECT_EQ(solids[k].at("name"), s.name);
    const std::string kind = solids[k].at("kind");
    EXPECT_EQ(kind, s.kind == Solid::Kind::kPlane  ? "plane"
                    : s.kind == Solid::Kind::kBox  ? "box"
                    : s.kind == Solid::Kind::kCylinder ? "cylinder"
                                                       : "sphere");
    const Pose expected = static_cast<int>(k) == scene.turntable ? state.world_from_turntable * s.pose : s.pose;
    expect_pose_near(pose_from_json(solids[k].at("world_from_solid")), expected, s.name);
  }
  expect_vec_near(vec3_from_json(j.at("light").at("position"), "light"), scene.capture.light.position, "light");
  EXPECT_EQ(j.at("frame").at("index").get<int>(), 3);
  EXPECT_EQ(j.at("frame").at("frames").get<int>(), 8);
  EXPECT_NEAR(j.at("frame").at("turntable_yaw").get<double>(), state.yaw, kTol);

  const Scene bare = scene_of("knife", 5, 0.0);
  const json b = frame_json(bare, frame_state(bare, 1, 2), 2);
  EXPECT_EQ(b.at("support").at("kind"), "table");
  EXPECT_FALSE(b.at("support").contains("world_from_support")) << "no turntable solid, no support pose";
}

TEST(SceneJson, CameraKeysAreAddedToTheObjectGiven) {
  json j = {{"format", "mine"}};
  CameraIntrinsics k = CameraIntrinsics().resized(320, 240);
  Pose camera = Pose::Identity();
  camera.linear() = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  camera.translation() = Vec3(0.1, -0.2, 0.9);
  set_camera_json(j, k, camera, false);
  j = through_text(j);
  EXPECT_EQ(j.at("format"), "mine") << "other keys are kept";
  EXPECT_EQ(j.at("image"), json({{"width", 320}, {"height", 240}}));
  EXPECT_EQ(j.at("camera").at("fx").get<double>(), k.fx);
  EXPECT_EQ(j.at("camera").at("cx").get<double>(), k.cx);
  expect_pose_near(pose_from_json(j.at("camera").at("world_from_camera")), camera, "world_from_camera");
  expect_pose_near(pose_from_json(j.at("camera").at("camera_from_world")) * camera, Pose::Identity(), "its inverse");
  EXPECT_FALSE(j.at("depth").at("noise").get<bool>());
  EXPECT_EQ(j.at("units").at("depth_png"), "mm");
  EXPECT_EQ(j.at("world").at("table_top_z").get<double>(), 0.0);
}

// --- a table-top scene --------------------------------------------------------------------------------------

TabletopScene tabletop_of(uint64_t seed) {
  TabletopSpec spec;
  for (const char* name : {"mug", "knife", "bottle", "spoon"}) spec.objects.push_back({name, std::nullopt});
  for (const char* name : {"peg", "string"}) spec.props.push_back({name, std::nullopt});
  spec.camera.intrinsics = CameraIntrinsics().resized(320, 240);
  spec.table_half_size = Vec2(0.35, 0.45);
  spec.depth_noise = false;
  return make_tabletop(spec, seed);
}

void expect_model_near(const ToolModel& a, const ToolModel& b, const std::string& what) {
  EXPECT_EQ(a.category, b.category) << what;
  EXPECT_NEAR(a.mass, b.mass, kTol) << what;
  expect_vec_near(a.center_of_mass, b.center_of_mass, what + " com");
  expect_vec_near(a.aabb_min, b.aabb_min, what + " aabb_min");
  expect_vec_near(a.aabb_max, b.aabb_max, what + " aabb_max");
  ASSERT_EQ(a.parts.size(), b.parts.size()) << what;
  for (size_t k = 0; k < a.parts.size(); ++k) {
    const ToolPart &p = a.parts[k], &q = b.parts[k];
    EXPECT_EQ(p.name, q.name) << what;
    EXPECT_EQ(p.affordance, q.affordance) << what << " " << p.name;
    EXPECT_EQ(p.ranks, q.ranks) << what << " " << p.name;
    EXPECT_EQ(p.outside_affordance, q.outside_affordance) << what << " " << p.name;
    EXPECT_EQ(p.outside_ranks, q.outside_ranks) << what << " " << p.name;
    expect_pose_near(p.pose, q.pose, what + " " + p.name);
    expect_shape_near(p.shape, q.shape, what + " " + p.name);
  }
}

TEST(TabletopJson, RoundTripGivesBackTheScenesGroundTruth) {
  const TabletopScene scene = tabletop_of(31);
  const json j = through_text(tabletop_json(scene));
  const TabletopScene back = tabletop_from_json(j);
  EXPECT_EQ(back.seed, 31u);
  EXPECT_EQ(back.intrinsics.width, 320);
  EXPECT_EQ(back.intrinsics.height, 240);
  EXPECT_EQ(back.intrinsics.fx, scene.intrinsics.fx);
  EXPECT_EQ(back.intrinsics.fy, scene.intrinsics.fy);
  EXPECT_EQ(back.intrinsics.cx, scene.intrinsics.cx);
  EXPECT_EQ(back.intrinsics.cy, scene.intrinsics.cy);
  expect_pose_near(back.world_from_camera, scene.world_from_camera, "world_from_camera");
  EXPECT_LE((back.table_half_size - scene.table_half_size).cwiseAbs().maxCoeff(), kTol);
  EXPECT_FALSE(back.capture.depth_noise);
  ASSERT_EQ(back.objects.size(), 4u);
  ASSERT_EQ(back.props.size(), 2u);
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const TabletopObject &o = scene.objects[i], &r = back.objects[i];
    EXPECT_EQ(r.name, o.name);
    EXPECT_EQ(r.category, o.category);
    EXPECT_EQ(r.unseen, o.unseen);
    EXPECT_EQ(r.instance, o.instance);
    expect_pose_near(r.world_from_object, o.world_from_object, o.name);
    expect_model_near(r.model, o.model, o.name);
  }
  EXPECT_TRUE(back.objects[2].unseen) << "the bottle";
  for (size_t i = 0; i < scene.props.size(); ++i) {
    const TabletopProp &p = scene.props[i], &r = back.props[i];
    EXPECT_EQ(r.name, p.name);
    EXPECT_EQ(r.instance, p.instance);
    EXPECT_EQ(r.prop.kind, p.prop.kind);
    EXPECT_EQ(r.prop.task_affordance, p.prop.task_affordance);
    expect_vec_near(r.prop.target, p.prop.target, p.name + " target");
    expect_vec_near(r.target_world, p.target_world, p.name + " target_world");
    expect_pose_near(r.world_from_prop, p.world_from_prop, p.name);
    expect_model_near(r.prop.model, p.prop.model, p.name);
  }
  // Written again, the ground truth is the same text (only the table's box, a solid, is not read back).
  const json again = through_text(tabletop_json(back));
  for (const char* key : {"format", "seed", "units", "image", "camera", "depth", "world", "objects", "props"})
    EXPECT_EQ(again.at(key).dump(), j.at(key).dump()) << key;
  EXPECT_EQ(again.at("table").at("half_size"), j.at("table").at("half_size"));
  EXPECT_TRUE(j.at("table").contains("world_from_table"));
  EXPECT_TRUE(j.at("table").contains("half_extents"));
}

TEST(TabletopJson, ObjectsCarryTheirRegionsAndCameraPoses) {
  const TabletopScene scene = tabletop_of(32);
  const json j = through_text(tabletop_json(scene));
  EXPECT_EQ(j.at("format"), "affctx-tabletop-1");
  const Pose camera_from_world = scene.world_from_camera.inverse();
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const TabletopObject& o = scene.objects[i];
    const json& jo = j.at("objects")[i];
    expect_pose_near(pose_from_json(jo.at("camera_from_object")), camera_from_world * o.world_from_object, o.name);
    std::set<int> labels;
    for (const ToolPart& p : o.model.parts) {
      labels.insert(p.affordance);
      if (p.outside_affordance) labels.insert(p.outside_affordance);
    }
    const std::vector<AffordanceRegion> truth = affordance_regions(o.model, o.world_from_object, 0.003);
    ASSERT_EQ(jo.at("regions").size(), truth.size()) << o.name;
    std::set<int> written;
    for (size_t k = 0; k < truth.size(); ++k) {
      const json& r = jo.at("regions")[k];
      const int id = r.at("affordance_id");
      written.insert(id);
      EXPECT_EQ(id, truth[k].affordance) << o.name;
      EXPECT_EQ(r.at("affordance"), affordance_names()[id]);
      EXPECT_EQ(r.at("points").get<size_t>(), truth[k].points.size()) << o.name;
      EXPECT_GT(truth[k].points.size(), 0u);
      const Vec3 c = vec3_from_json(r.at("centroid"), "c"), lo = vec3_from_json(r.at("aabb_min"), "lo"),
                 hi = vec3_from_json(r.at("aabb_max"), "hi");
      expect_vec_near(c, truth[k].centroid, o.name + " centroid");
      for (int a = 0; a < 3; ++a) {
        EXPECT_LE(lo[a], c[a]) << o.name;
        EXPECT_LE(c[a], hi[a]) << o.name;
      }
      EXPECT_GT(lo.z(), -1e-6) << o.name << ": on or above the table";
    }
    EXPECT_EQ(written, labels) << o.name << ": one region per affordance of its parts";
  }
  for (const json& p : j.at("props")) {
    EXPECT_EQ(p.at("task_affordance"), affordance_names()[p.at("task_affordance_id").get<int>()]);
    for (const json& part : p.at("parts")) {
      EXPECT_EQ(part.at("affordance"), "background");
      EXPECT_EQ(part.at("affordance_id").get<int>(), 0);
    }
  }
}

void expect_tabletop_invalid(const json& j, const std::vector<std::string>& words, const std::string& what) {
  try {
    tabletop_from_json(j);
    ADD_FAILURE() << what << ": must throw";
  } catch (const std::invalid_argument& e) {
    for (const std::string& w : words) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << what << ": " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": threw " << e.what() << ", not std::invalid_argument";
  }
}

TEST(TabletopJson, MalformedInputNamesTheKey) {
  const json good = tabletop_json(tabletop_of(33));
  ASSERT_NO_THROW(tabletop_from_json(good));
  json j = good;
  j["format"] = "affctx-scene-1";
  expect_tabletop_invalid(j, {"format", "affctx-scene-1"}, "another format");
  j = good;
  j.erase("seed");
  expect_tabletop_invalid(j, {"seed"}, "no seed");
  j = good;
  j["camera"].erase("fx");
  expect_tabletop_invalid(j, {"camera", "fx"}, "no focal length");
  j = good;
  j["depth"].erase("noise");
  expect_tabletop_invalid(j, {"depth", "noise"}, "no depth noise");
  j = good;
  j["table"].erase("half_size");
  expect_tabletop_invalid(j, {"table", "half_size"}, "no table size");
  j = good;
  j["objects"][1]["parts"][0]["geometry"]["shape"] = "blob";
  expect_tabletop_invalid(j, {"objects[1]", "unknown shape", "blob"}, "an unknown shape");
  j = good;
  j["objects"][0]["parts"][0]["ranks"] = {1, 2, 0, 0, 0, 0};
  expect_tabletop_invalid(j, {"objects[0]", "ranks", "7"}, "six ranks");
  j = good;
  j["objects"][2]["aabb_min"] = {0.0, 0.0};
  expect_tabletop_invalid(j, {"objects[2]", "[x, y, z]"}, "a 2D point");
  j = good;
  j["objects"][3]["mass"] = "heavy";
  // The object is named, the key is not (nlohmann's type_error carries no key): reported as a gap in the message.
  expect_tabletop_invalid(j, {"objects[3]", "number"}, "a mass that is not a number");
  j = good;
  j["props"][1].erase("target");
  expect_tabletop_invalid(j, {"props[1]", "target"}, "a prop without its target");
  j = good;
  j["props"][0]["world_from_prop"][0][0] = 2.0;
  expect_tabletop_invalid(j, {"props[0]", "rigid"}, "a scaled pose");
  expect_tabletop_invalid(json::array(), {"format"}, "not an object");
}

}  // namespace
}  // namespace affctx::sim
