// Table-top scenes: the rendered ground truth back-projects onto the objects' true surfaces with the labels of
// their parts, objects never overlap and rest on the table, scenes are a function of their seed, the unseen
// objects are built, rest stably and carry the affordances given them, the props' targets are where their
// geometry is, and the scene JSON reads back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/affordance_truth.h"
#include "sim/placement.h"
#include "sim/props.h"
#include "sim/scene_json.h"
#include "sim/tabletop.h"
#include "sim/tabletop_json.h"
#include "sim/unseen_models.h"
#include "tests/sim/rest_check.h"

namespace affctx::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The affordances given to each unseen object (sim/unseen_models.h's table), written out here independently.
const std::map<std::string, std::set<int>>& unseen_affordances() {
  static const std::map<std::string, std::set<int>> table = {
      {"screwdriver", {1, 2}},    {"bottle", {4, 7}},        {"computer_mouse", {7}}, {"plate", {6}},
      {"jar", {4, 7}},            {"can", {4, 7}},           {"griddle_turner", {1, 6}},
      {"grill_spatula", {1, 6}},  {"pie_server", {1, 2, 6}}, {"letter_opener", {1, 2}}};
  return table;
}

TabletopSpec spec_of(std::vector<std::string> objects, std::vector<std::string> props, bool noise) {
  TabletopSpec spec;
  for (auto& o : objects) spec.objects.push_back({o, std::nullopt});
  for (auto& p : props) spec.props.push_back({p, std::nullopt});
  spec.depth_noise = noise;
  return spec;
}

// The labels a part's surface can carry.
bool part_carries(const ToolPart& p, int label) { return p.affordance == label || p.outside_affordance == label; }

// With the noise off, every pixel of an object or prop back-projects (with the JSON's intrinsics and pose) to
// within 1 mm of that object's surface (depth is whole millimetres), and its label is what affordance_at says
// of the point: everywhere but where two parts of different labels meet within the depth's rounding, and even
// there a part within 1 mm carries the label.
TEST(Tabletop, BackProjectedPixelsLieOnTheirObjectsSurfaceWithItsLabels) {
  const std::vector<TabletopSpec> specs = {
      spec_of({"knife", "mug", "spoon", "hammer"}, {"peg"}, false),
      spec_of({"screwdriver", "bottle", "pie_server", "can", "computer_mouse"}, {"string", "beans"}, false),
      spec_of({"turner", "bowl", "scissors", "plate", "jar"}, {}, false)};
  uint64_t seed = 3;
  for (const TabletopSpec& spec : specs) {
    const TabletopScene scene = make_tabletop(spec, ++seed);
    const TabletopFrame frame = render_tabletop(scene);
    const TabletopScene truth = tabletop_from_json(nlohmann::json::parse(tabletop_json(scene).dump()));
    const CameraIntrinsics& k = truth.intrinsics;
    std::map<int, const ToolModel*> models;
    std::map<int, Pose> poses;
    std::map<int, std::string> names;
    for (const TabletopObject& o : truth.objects) {
      models[o.instance] = &o.model;
      poses[o.instance] = o.world_from_object;
      names[o.instance] = o.name;
    }
    for (const TabletopProp& p : truth.props) {
      models[p.instance] = &p.prop.model;
      poses[p.instance] = p.world_from_prop;
      names[p.instance] = p.name;
    }
    std::map<int, int> pixels, mismatched;
    std::map<int, double> worst;
    for (int v = 0; v < frame.depth.rows; ++v) {
      for (int u = 0; u < frame.depth.cols; ++u) {
        const int instance = frame.instance.at<uint8_t>(v, u);
        const int label = frame.label.at<uint8_t>(v, u);
        if (instance == 0) {
          ASSERT_EQ(label, 0) << "a labelled pixel outside every object at " << u << "," << v;
          continue;
        }
        ASSERT_TRUE(models.count(instance)) << "instance " << instance << " names no object";
        const double z = frame.depth.at<uint16_t>(v, u) / 1000.0;
        ASSERT_GT(z, 0) << "noise off, yet an object pixel has no depth";
        const Vec3 world = truth.world_from_camera * Vec3((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z);
        const ToolModel& model = *models[instance];
        const Pose& pose = poses[instance];
        const double distance = std::abs(object_distance(model, pose, world));
        worst[instance] = std::max(worst[instance], distance);
        ++pixels[instance];
        if (affordance_at(model, pose, world, 0.0015) != label) {
          ++mismatched[instance];
          const Vec3 local = pose.inverse() * world;
          double nearest_with_label = 1e9;
          for (const ToolPart& p : model.parts)
            if (part_carries(p, label) || (label == 0 && p.affordance == 0))
              nearest_with_label = std::min(nearest_with_label, std::abs(sdf(p.shape, p.pose.inverse() * local)));
          EXPECT_LT(nearest_with_label, 0.001) << names[instance] << " at " << u << "," << v << ": label " << label
                                               << " is on no part within 1 mm";
        }
      }
    }
    for (const auto& [instance, name] : names) {
      EXPECT_GT(pixels[instance], 40) << name << " should be seen from the default camera";
      EXPECT_LT(worst[instance], 0.001) << name << ": a back-projected pixel lies " << worst[instance] * 1000
                                        << " mm off its surface";
      EXPECT_LE(mismatched[instance], pixels[instance] / 50 + 2)
          << name << ": labels differ from affordance_at on " << mismatched[instance] << " of " << pixels[instance];
    }
    for (const TabletopProp& p : truth.props)
      EXPECT_EQ(cv::countNonZero((frame.instance == p.instance) & (frame.label != 0)), 0)
          << p.name << ": a prop carries no affordance";
  }
}

// Grid points inside `model` (object frame), about `step` apart.
std::vector<Vec3> interior_points(const ToolModel& model, double step) {
  std::vector<Vec3> points;
  for (double x = model.aabb_min.x(); x <= model.aabb_max.x(); x += step)
    for (double y = model.aabb_min.y(); y <= model.aabb_max.y(); y += step)
      for (double z = model.aabb_min.z(); z <= model.aabb_max.z(); z += step / 2)
        if (tool_sdf(model, Vec3(x, y, z)) < 0) points.emplace_back(x, y, z);
  return points;
}

// Checked on the solids themselves, not on the footprints the placement used: every point of one object is at
// least the margin (less a little for the sampling) from every other, and every object rests on the table.
TEST(Tabletop, ObjectsAndPropsDoNotOverlapAndRestOnTheTable) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    TabletopSpec spec = spec_of({}, {"peg", "string", "beans"}, true);
    spec.random_objects = 5;
    spec.random_unseen = seed % 2 == 0;
    const TabletopScene scene = make_tabletop(spec, seed);
    ASSERT_EQ(scene.objects.size(), 5u);
    std::vector<std::pair<const ToolModel*, Pose>> all;
    for (const TabletopObject& o : scene.objects) {
      EXPECT_EQ(o.unseen, spec.random_unseen) << o.name;
      all.emplace_back(&o.model, o.world_from_object);
    }
    for (const TabletopProp& p : scene.props) all.emplace_back(&p.prop.model, p.world_from_prop);
    for (size_t a = 0; a < all.size(); ++a) {
      const auto& [model, pose] = all[a];
      EXPECT_NEAR(pose.translation().z(), 0, 1e-12);
      EXPECT_NEAR((pose.linear() * Vec3::UnitZ() - Vec3::UnitZ()).norm(), 0, 1e-12) << "turned about z only";
      EXPECT_NEAR(model->aabb_min.z(), 0, 1e-9) << "resting on the table top";
      const std::vector<Vec3> inside = interior_points(*model, 0.004);
      ASSERT_FALSE(inside.empty());
      for (const Vec3& p : inside) {
        const Vec3 w = pose * p;
        EXPECT_LE(std::abs(w.x()), scene.table_half_size.x() + 1e-9);
        EXPECT_LE(std::abs(w.y()), scene.table_half_size.y() + 1e-9);
      }
      for (size_t b = 0; b < all.size(); ++b) {
        if (a == b) continue;
        // b lies in its bounding box: points farther than the margin from that box are farther from b.
        const ToolModel& other = *all[b].first;
        const Pose b_from_world = all[b].second.inverse();
        double nearest = 1e9;
        for (const Vec3& p : inside) {
          const Vec3 q = b_from_world * (pose * p);
          const Vec3 outside = (other.aabb_min - q).cwiseMax(q - other.aabb_max).cwiseMax(0.0);
          if (outside.norm() > spec.margin_m) continue;
          nearest = std::min(nearest, tool_sdf(other, q));
        }
        EXPECT_GT(nearest, spec.margin_m - 0.005) << "seed " << seed << ": items " << a << " and " << b << " touch";
      }
    }
  }
}

TEST(Tabletop, FootprintOverlapAgreesWithSampledRectangles) {
  Rng rng(4);
  int overlaps = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Footprint a{Vec2(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)), rng.uniform(-kPi, kPi),
                      Vec2(rng.uniform(0.01, 0.1), rng.uniform(0.01, 0.05))};
    const Footprint b{Vec2(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)), rng.uniform(-kPi, kPi),
                      Vec2(rng.uniform(0.01, 0.1), rng.uniform(0.01, 0.05))};
    // Dense samples of a: is any inside b?
    bool sampled = false;
    const Vec2 ax(std::cos(a.yaw), std::sin(a.yaw)), ay(-std::sin(a.yaw), std::cos(a.yaw));
    const Vec2 bx(std::cos(b.yaw), std::sin(b.yaw)), by(-std::sin(b.yaw), std::cos(b.yaw));
    for (double s = -1; s <= 1 && !sampled; s += 0.01)
      for (double t = -1; t <= 1 && !sampled; t += 0.01) {
        const Vec2 q = a.centre + s * a.half.x() * ax + t * a.half.y() * ay - b.centre;
        sampled = std::abs(q.dot(bx)) <= b.half.x() && std::abs(q.dot(by)) <= b.half.y();
      }
    const bool exact = footprints_overlap(a, b, 0);
    overlaps += exact;
    if (sampled) {
      EXPECT_TRUE(exact) << "trial " << trial << ": sampled points of a lie in b";
    }
  }
  EXPECT_GT(overlaps, 30);
  EXPECT_LT(overlaps, 270);
}

TEST(Tabletop, DeterministicPerSeed) {
  TabletopSpec spec = spec_of({"ladle", "jar"}, {"beans"}, true);
  spec.random_objects = 2;
  spec.camera.intrinsics = spec.camera.intrinsics.resized(320, 240);
  const TabletopFrame a = render_tabletop(make_tabletop(spec, 7)), b = render_tabletop(make_tabletop(spec, 7));
  EXPECT_EQ(cv::countNonZero(cv::Mat(a.bgr != b.bgr).reshape(1)), 0);
  EXPECT_EQ(cv::countNonZero(a.depth != b.depth), 0);
  EXPECT_EQ(cv::countNonZero(a.label != b.label), 0);
  EXPECT_EQ(cv::countNonZero(a.instance != b.instance), 0);
  EXPECT_EQ(tabletop_json(make_tabletop(spec, 7)).dump(), tabletop_json(make_tabletop(spec, 7)).dump());
  const TabletopScene other = make_tabletop(spec, 8);
  const TabletopFrame c = render_tabletop(other);
  EXPECT_GT(cv::countNonZero(a.instance != c.instance), 100) << "another seed, other poses";
  EXPECT_NE(tabletop_json(make_tabletop(spec, 7)).dump(), tabletop_json(other).dump());
}

TEST(UnseenModels, BuildRestStablyAndCarryTheirAffordancesAtRealSizes) {
  ASSERT_EQ(unseen_object_names().size(), unseen_affordances().size());
  for (const auto& [name, affordances] : unseen_affordances()) {
    ASSERT_TRUE(is_unseen_object(name)) << name;
    for (int instance = 1; instance <= 3; ++instance) {
      Rng rng(500 + 31 * instance + std::hash<std::string>{}(name) % 1000);
      const ToolModel tool = build_unseen_model(name, rng);
      const std::string what = name + " " + std::to_string(instance);
      std::set<int> labels;
      for (const ToolPart& p : tool.parts) {
        labels.insert(p.affordance);
        if (p.outside_affordance) labels.insert(p.outside_affordance);
        EXPECT_EQ(p.ranks[p.affordance - 1], 1) << what << " " << p.name << ": its own affordance ranks first";
      }
      EXPECT_EQ(labels, affordances) << what;
      std::set<int> regions;
      for (const AffordanceRegion& r : affordance_regions(tool, Pose::Identity(), 0.003)) {
        EXPECT_GT(r.points.size(), 5u) << what << " " << affctx::affordance_names()[r.affordance];
        regions.insert(r.affordance);
      }
      EXPECT_EQ(regions, affordances) << what << ": every affordance has surface to show";
      const Vec3 size = tool.aabb_max - tool.aabb_min;
      EXPECT_GT(size.maxCoeff(), 0.09) << what;  // the smallest (a computer mouse, a jar) are about 10 cm
      EXPECT_LT(size.maxCoeff(), 0.50) << what;  // the largest (a grill spatula) under half a metre
      EXPECT_GT(tool.mass, 0.01) << what;
      EXPECT_LT(tool.mass, 2.0) << what;
      testing::expect_rests_stably(tool, what);
    }
  }
  Rng rng(1);
  EXPECT_THROW(build_unseen_model("teapot", rng), std::invalid_argument);
}

const ToolPart& part_named(const ToolModel& m, const std::string& name) {
  for (const ToolPart& p : m.parts)
    if (p.name == name) return p;
  throw std::runtime_error("no part " + name);
}
double part_distance(const ToolPart& p, const Vec3& q) { return sdf(p.shape, p.pose.inverse() * q); }
double part_top(const ToolPart& p) {
  return p.pose.translation().z() + support(p.shape, p.pose.linear().transpose() * Vec3::UnitZ());
}
double part_bottom(const ToolPart& p) {
  return p.pose.translation().z() - support(p.shape, -(p.pose.linear().transpose() * Vec3::UnitZ()));
}

TEST(Props, TargetsAreWhereTheirGeometryIs) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    Rng rng(seed);
    const PropModel peg = build_prop("peg", rng);
    const ToolPart& pin = part_named(peg.model, "peg");
    const ToolPart& block = part_named(peg.model, "block");
    EXPECT_NEAR(part_distance(pin, peg.target), 0, 1e-9) << "the target is on the peg's surface";
    EXPECT_NEAR(peg.target.z(), part_top(pin), 1e-9) << "at its top";
    EXPECT_NEAR(peg.target.z(), peg.model.aabb_max.z(), 1e-9) << "the highest point of the prop";
    EXPECT_LT(part_distance(pin, peg.target - Vec3(0, 0, 0.003)), 0) << "its top centre: inside just below";
    EXPECT_NEAR(part_top(pin) - part_top(block), part_top(block) - part_bottom(pin), 1e-9) << "half in the slot";
    // Half-way down the slot: clear of the block at the peg's surface, the slot's wall within 2.5 mm of it.
    const Vec3 in_slot(peg.target.x(), peg.target.y(), (part_top(block) + part_bottom(pin)) / 2);
    const Vec3 side(pin.shape.radius, 0, 0);
    EXPECT_NEAR(part_distance(pin, in_slot + side), 0, 1e-9);
    EXPECT_GT(part_distance(block, in_slot + side), 0) << "the peg fits its slot";
    EXPECT_LT(part_distance(block, in_slot + side + Vec3(0.0025, 0, 0)), 0) << "the slot's wall is around the peg";
    EXPECT_EQ(peg.task_affordance, affctx::kPound);

    const PropModel string = build_prop("string", rng);
    const ToolPart& cord = part_named(string.model, "string");
    EXPECT_NEAR(part_distance(cord, string.target), -cord.shape.ra, 1e-9) << "on the string's axis";
    EXPECT_NEAR((string.target - cord.shape.a).norm(), (string.target - cord.shape.b).norm(), 1e-9) << "its midpoint";
    std::vector<double> posts;
    for (const ToolPart& p : string.model.parts)
      if (p.name == "post") {
        posts.push_back(p.pose.translation().x());
        EXPECT_GT(part_top(p), string.target.z()) << "the posts hold the string up";
      }
    ASSERT_EQ(posts.size(), 2u);
    EXPECT_NEAR(string.target.x(), (posts[0] + posts[1]) / 2, 1e-9);
    EXPECT_GT(string.target.z(), 0.05) << "the string is clear of the table";
    EXPECT_EQ(string.task_affordance, affctx::kCut);

    const PropModel beans = build_prop("beans", rng);
    EXPECT_LT(std::abs(tool_sdf(beans.model, beans.target)), 1e-5) << "on the heap's surface";
    Vec2 centre = Vec2::Zero();
    for (const ToolPart& p : beans.model.parts) centre += ((p.shape.a + p.shape.b) / 2 + p.pose.translation()).head<2>();
    centre /= static_cast<double>(beans.model.parts.size());
    EXPECT_LT((beans.target.head<2>() - centre).norm(), 0.015) << "near the heap's centre";
    EXPECT_GT(beans.target.z(), beans.model.aabb_max.z() - 0.002) << "on its top";
    EXPECT_GT(beans.model.aabb_max.z(), 0.012) << "a heap: beans on beans on beans";
    EXPECT_LT(beans.model.aabb_max.z(), 0.05);
    EXPECT_LT(std::max(beans.model.aabb_max.x() - beans.model.aabb_min.x(),
                       beans.model.aabb_max.y() - beans.model.aabb_min.y()), 0.12) << "a heap, not a scatter";
    EXPECT_EQ(beans.task_affordance, affctx::kScoop);
    for (const PropModel* p : {&peg, &string, &beans})
      for (const ToolPart& part : p->model.parts) EXPECT_EQ(part.affordance, 0) << p->kind;
  }
  Rng rng(1);
  EXPECT_THROW(build_prop("anvil", rng), std::invalid_argument);
}

TEST(Tabletop, PropsTargetsInTheWorldAndJsonRoundTrip) {
  TabletopSpec spec = spec_of({"cup", "letter_opener"}, {"peg", "string", "beans"}, true);
  spec.objects[0].pose = Vec3(0.1, -0.2, 0.5);
  const TabletopScene scene = make_tabletop(spec, 12);
  EXPECT_NEAR((scene.objects[0].world_from_object.translation() - Vec3(0.1, -0.2, 0)).norm(), 0, 1e-12)
      << "a fixed pose is kept";
  const TabletopScene back = tabletop_from_json(nlohmann::json::parse(tabletop_json(scene).dump()));
  ASSERT_EQ(back.objects.size(), scene.objects.size());
  ASSERT_EQ(back.props.size(), scene.props.size());
  EXPECT_TRUE(back.world_from_camera.isApprox(scene.world_from_camera, 1e-12));
  for (size_t i = 0; i < scene.props.size(); ++i) {
    const TabletopProp& p = scene.props[i];
    EXPECT_LT((p.target_world - p.world_from_prop * p.prop.target).norm(), 1e-12);
    EXPECT_LT((back.props[i].target_world - p.target_world).norm(), 1e-12);
    EXPECT_EQ(back.props[i].prop.kind, p.prop.kind);
    EXPECT_EQ(back.props[i].instance, p.instance);
  }
  Rng rng(2);
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const TabletopObject& o = scene.objects[i];
    EXPECT_EQ(back.objects[i].name, o.name);
    EXPECT_EQ(back.objects[i].unseen, o.unseen);
    EXPECT_TRUE(back.objects[i].world_from_object.isApprox(o.world_from_object, 1e-12));
    for (int k = 0; k < 200; ++k) {
      const Vec3 p = o.world_from_object * Vec3(rng.uniform(o.model.aabb_min.x(), o.model.aabb_max.x()),
                                                rng.uniform(o.model.aabb_min.y(), o.model.aabb_max.y()),
                                                rng.uniform(o.model.aabb_min.z(), o.model.aabb_max.z()));
      EXPECT_EQ(affordance_at(back.objects[i].model, back.objects[i].world_from_object, p, 0.004),
                affordance_at(o.model, o.world_from_object, p, 0.004));
      EXPECT_NEAR(object_distance(back.objects[i].model, back.objects[i].world_from_object, p),
                  object_distance(o.model, o.world_from_object, p), 1e-12);
    }
  }
  nlohmann::json broken = tabletop_json(scene);
  broken["objects"][1].erase("world_from_object");
  try {
    tabletop_from_json(broken);
    ADD_FAILURE() << "a missing key must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("objects[1]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("world_from_object"), std::string::npos) << e.what();
  }
}

TEST(Tabletop, ErrorsNameTheBadItem) {
  try {
    make_tabletop(spec_of({"knife", "teapot"}, {}, true), 1);
    ADD_FAILURE() << "an unknown object must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("teapot"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make_tabletop(spec_of({}, {"anvil"}, true), 1), std::invalid_argument);
  TabletopSpec crowded = spec_of({"saw", "shovel", "pot", "plate", "saw", "shovel"}, {}, true);
  crowded.table_half_size = Vec2(0.2, 0.2);
  try {
    make_tabletop(crowded, 1);
    ADD_FAILURE() << "six large objects do not fit on a 40 cm table";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot place"), std::string::npos) << e.what();
  }
  TabletopSpec colliding = spec_of({"mug", "cup"}, {}, true);
  colliding.objects[0].pose = Vec3(0, 0, 0);
  colliding.objects[1].pose = Vec3(0.01, 0, 0);
  try {
    make_tabletop(colliding, 1);
    ADD_FAILURE() << "two objects fixed at one place must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cup_1"), std::string::npos) << e.what();
  }
}

TEST(Tabletop, CameraLooksDownAtTheTable) {
  TabletopCamera camera;
  const Pose pose = camera.pose();
  EXPECT_NEAR(std::asin(-pose.linear().col(2).z()) * 180 / kPi, 70, 1e-9);
  EXPECT_NEAR((pose.translation() - camera.look_at).norm(), 1.0, 1e-12);
  EXPECT_NEAR(pose.linear().col(0).z(), 0, 1e-12) << "no roll: the image's x axis is level";
  EXPECT_LT(pose.linear().col(1).z(), 0) << "the image's y axis points down";
  EXPECT_TRUE((pose.linear().transpose() * pose.linear()).isIdentity(1e-12));
  const Vec3 centre = pose.inverse() * camera.look_at;
  EXPECT_NEAR(centre.x(), 0, 1e-12);
  EXPECT_NEAR(centre.y(), 0, 1e-12);
  camera.elevation_deg = 90;
  const Pose top_down = camera.pose();
  EXPECT_TRUE(top_down.matrix().allFinite()) << "straight down is defined";
  EXPECT_NEAR(top_down.linear().col(2).z(), -1, 1e-12);
}

}  // namespace
}  // namespace affctx::sim
