// The 3D synthetic world: primitive distances and supports, tools at real sizes resting stably, the rendered
// depth back-projecting onto the tools' true surfaces, labels by part, and determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/render.h"
#include "sim/scene.h"
#include "sim/scene_json.h"
#include "sim/shape.h"
#include "sim/tool_model.h"
#include "tests/sim/rest_check.h"

namespace affctx::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The UMD table of categories and their affordances (label ids), written out here independently of sim/.
const std::map<std::string, std::set<int>>& umd_affordances() {
  static const std::map<std::string, std::set<int>> table = {
      {"bowl", {4}},        {"cup", {4, 7}},     {"hammer", {1, 5}},  {"knife", {1, 2}},  {"ladle", {1, 4}},
      {"mallet", {1, 5}},   {"mug", {1, 4, 7}},  {"pot", {4, 7}},     {"saw", {1, 2}},    {"scissors", {1, 2}},
      {"scoop", {1, 3}},    {"shears", {1, 2}},  {"shovel", {1, 6}},  {"spoon", {1, 3}},  {"tenderizer", {1, 5}},
      {"trowel", {1, 3}},   {"turner", {1, 6}}};
  return table;
}


// Points on the surface: random points pulled onto it along the distance gradient.
std::vector<Vec3> surface_points(const Shape& s, Rng& rng, int n) {
  const double reach = 0.16;  // beyond every test shape
  std::vector<Vec3> points;
  for (int i = 0; i < n; ++i) {
    Vec3 p(rng.uniform(-reach, reach), rng.uniform(-reach, reach), rng.uniform(-reach, reach));
    for (int it = 0; it < 30 && std::abs(sdf(s, p)) > 1e-9; ++it) p -= sdf(s, p) * sdf_gradient(s, p).normalized();
    if (std::abs(sdf(s, p)) < 1e-7) points.push_back(p);
  }
  return points;
}

std::vector<Shape> exact_shapes() {
  return {capsule(Vec3(-0.05, 0, 0), Vec3(0.04, 0.01, 0.005), 0.012),
          round_cone(Vec3(-0.05, 0, 0), Vec3(0.05, 0, 0.01), 0.015, 0.008),
          cylinder(0.03, 0.02, 0.004),
          box(Vec3(0.04, 0.02, 0.01), 0.002),
          torus_arc(0.03, 0.005, kPi * 0.6),
          prism({{0, -0.01}, {0.08, -0.012}, {0.1, 0}, {0.06, 0.015}, {0, 0.01}}, 0.002)};
}

TEST(Shapes, ExactDistancesHaveUnitGradientAndMatchAClosedForm) {
  Rng rng(3);
  for (const Shape& s : exact_shapes()) {
    for (int i = 0; i < 300; ++i) {
      const Vec3 p(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
      if (std::abs(sdf(s, p)) < 1e-3) continue;  // away from creases of the distance field
      EXPECT_NEAR(sdf_gradient(s, p).norm(), 1.0, 2e-3) << shape_kind_name(s.kind) << " at " << p.transpose();
    }
  }
  // A capsule is the set within r of a segment.
  const Shape c = capsule(Vec3(-0.05, 0, 0), Vec3(0.04, 0.01, 0.005), 0.012);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
    const Vec3 ab = c.b - c.a;
    const double t = std::clamp((p - c.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    EXPECT_NEAR(sdf(c, p), (p - (c.a + t * ab)).norm() - c.ra, 1e-12);
  }
}

TEST(Shapes, SupportBoundsTheSurfaceTightly) {
  Rng rng(5);
  std::vector<Shape> shapes = exact_shapes();
  shapes.push_back(shell(0.03, 0.002, -0.01, Vec3(1.4, 1, 0.9)));
  shapes.push_back(container(0.03, 0.04, 0.09, 0.004, 0.006));
  shapes.push_back(prism({{0, -0.03}, {0.12, -0.02}, {0.14, 0}, {0.12, 0.02}, {0, 0.03}}, 0.002, 0.06));
  for (const Shape& s : shapes) {
    const std::vector<Vec3> points = surface_points(s, rng, 6000);
    ASSERT_GT(points.size(), 500u) << shape_kind_name(s.kind);
    for (int k = 0; k < 20; ++k) {
      const Vec3 d = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
      double best = -1e9;
      for (const Vec3& p : points) best = std::max(best, p.dot(d));
      const double h = support(s, d);
      EXPECT_GE(h, best - 1e-4) << shape_kind_name(s.kind) << ": the support must bound every surface point";
      EXPECT_LT(h, best + 3e-3) << shape_kind_name(s.kind) << ": and be tight (sampled surface), direction "
                                << d.transpose();
    }
  }
}

TEST(Shapes, JsonRoundTrip) {
  std::vector<Shape> shapes = exact_shapes();
  shapes.push_back(shell(0.03, 0.002, -0.01, Vec3(1.4, 1, 0.9)));
  shapes.push_back(container(0.03, 0.04, 0.09, 0.004, 0.006));
  shapes.push_back(prism({{0, -0.03}, {0.1, 0}, {0, 0.03}}, 0.002, 0.06, {{{0.01, -0.005}, {0.03, 0}, {0.01, 0.005}}}));
  Rng rng(1);
  for (const Shape& s : shapes) {
    const Shape back = shape_from_json(nlohmann::json::parse(shape_to_json(s).dump()));
    for (int i = 0; i < 50; ++i) {
      const Vec3 p(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
      EXPECT_DOUBLE_EQ(sdf(s, p), sdf(back, p)) << shape_kind_name(s.kind);
    }
  }
  EXPECT_THROW(shape_from_json(nlohmann::json{{"shape", "cylinder"}, {"radius", 1}}), std::invalid_argument);
  EXPECT_THROW(shape_from_json(nlohmann::json{{"shape", "blob"}}), std::invalid_argument);
}

ToolModel tool_of(const std::string& category, int instance) {
  Rng rng(1000 + 17 * instance + std::hash<std::string>{}(category) % 1000);
  return build_tool_model(category, rng);
}

TEST(Tools, EveryCategoryCarriesItsAffordancesAtRealSizes) {
  for (const auto& [category, affordances] : umd_affordances()) {
    for (int instance = 1; instance <= 3; ++instance) {
      const ToolModel tool = tool_of(category, instance);
      std::set<int> labels;
      for (const ToolPart& p : tool.parts) {
        labels.insert(p.affordance);
        if (p.outside_affordance) labels.insert(p.outside_affordance);
        EXPECT_EQ(p.ranks[p.affordance - 1], 1) << category << " " << p.name << ": its own affordance ranks first";
      }
      EXPECT_EQ(labels, affordances) << category;
      const Vec3 size = tool.aabb_max - tool.aabb_min;
      EXPECT_GT(size.maxCoeff(), 0.07) << category;  // the smallest UMD tools (cups) are about 7 cm
      EXPECT_LT(size.maxCoeff(), 0.50) << category;
      EXPECT_GT(tool.mass, 0.005) << category;
      EXPECT_LT(tool.mass, 3.0) << category;
    }
  }
  Rng rng(1);
  EXPECT_THROW(build_tool_model("teapot", rng), std::invalid_argument);
}

// Resting: the tool touches its support (some of it within 1 mm of z = 0), nothing of it is sunk below it by
// more than 1 mm, its centre of mass lies over the polygon of its contact points, and tipping it by 1.7 degrees
// any way does not lower the centre of mass (by more than 0.01 mm: a bowl rocks on a nearly flat minimum).
TEST(Tools, RestStablyOnTheirSupport) {
  for (const auto& entry : umd_affordances()) {
    const std::string& category = entry.first;
    for (int instance = 1; instance <= 3; ++instance)
      testing::expect_rests_stably(tool_of(category, instance), category + " " + std::to_string(instance));
  }
}

Scene test_scene(const std::string& category, uint64_t seed, bool noise) {
  Rng tool_rng(seed);
  const ToolModel tool = build_tool_model(category, tool_rng);
  SceneOptions options;
  options.depth_noise = noise;
  Rng rng(seed + 1);
  return make_scene(tool, category + "_01", options, rng);
}

// With the noise off, every tool pixel's depth back-projects (with the JSON's intrinsics and poses) onto the
// surface of the part its label names, to within 1 mm (depth is written in whole millimetres).
TEST(Render, BackProjectedPixelsLieOnTheToolsTrueSurface) {
  int all_checked = 0, all_exact = 0;
  for (const std::string category : {"knife", "mug", "saw", "spoon", "hammer", "bowl", "scissors", "turner"}) {
    const Scene scene = test_scene(category, 11, false);
    const FrameState state = frame_state(scene, 3, 10);
    const RenderedFrame frame = render_frame(scene, state, 5);
    const nlohmann::json j = nlohmann::json::parse(frame_json(scene, state, 10).dump());
    const auto& cam = j["camera"];
    const double fx = cam["fx"], fy = cam["fy"], cx = cam["cx"], cy = cam["cy"];
    const Pose world_from_camera = pose_from_json(cam["world_from_camera"]);
    struct JsonPart {
      Shape shape;
      Pose part_from_world;
      int affordance;
      bool exact;
    };
    std::vector<JsonPart> parts;
    for (const auto& p : j["tools"][0]["parts"])
      parts.push_back({shape_from_json(p["geometry"]), pose_from_json(p["world_from_part"]).inverse(),
                       p["affordance_id"].get<int>(), p["geometry"]["sdf_exact"].get<bool>()});
    int checked = 0, exact = 0;
    double worst = 0;
    for (int v = 0; v < frame.depth.rows; ++v) {
      for (int u = 0; u < frame.depth.cols; ++u) {
        const int k = frame.part.at<int16_t>(v, u);
        if (k < 0) continue;
        const double z = frame.depth.at<uint16_t>(v, u) / 1000.0;
        ASSERT_GT(z, 0) << category << ": noise off, yet a tool pixel has no depth";
        const Vec3 world = world_from_camera * Vec3((u - cx) * z / fx, (v - cy) * z / fy, z);
        const JsonPart& part = parts[k];
        const double distance = std::abs(sdf(part.shape, part.part_from_world * world));
        worst = std::max(worst, distance);
        ++checked;
        exact += part.exact;
        if (part.shape.kind != ShapeKind::kContainer) {
          EXPECT_EQ(frame.label.at<uint8_t>(v, u), part.affordance) << category << " at " << u << "," << v;
        }
      }
    }
    EXPECT_GT(checked, 300) << category << ": the tool should cover a few hundred pixels at least";
    all_checked += checked;
    all_exact += exact;
    EXPECT_LT(worst, 0.001) << category << ": a back-projected pixel lies " << worst * 1000 << " mm off the surface";
  }
  // Distances of the shells, containers and bent or holed prisms are lower bounds; the rest are exact.
  EXPECT_GT(all_exact, all_checked / 3) << "most pixels should be checked against exact distances";
}

TEST(Render, ContainersLabelTheirInsideAndOutside) {
  const Scene scene = test_scene("mug", 21, false);
  const RenderedFrame frame = render_frame(scene, frame_state(scene, 1, 4), 1);
  EXPECT_GT(cv::countNonZero(frame.label == 4), 30) << "the inside: contain";
  EXPECT_GT(cv::countNonZero(frame.label == 7), 30) << "the outside of the wall: wrap-grasp";
  for (int k = 0; k < 7; ++k)
    EXPECT_EQ(cv::countNonZero((frame.label == k + 1) != (frame.ranks[k] == 1)), 0) << "label == (rank == 1)";
}

TEST(Render, DeterministicPerSeed) {
  const Scene a = test_scene("ladle", 7, true), b = test_scene("ladle", 7, true);
  const RenderedFrame fa = render_frame(a, frame_state(a, 2, 5), 9), fb = render_frame(b, frame_state(b, 2, 5), 9);
  EXPECT_EQ(cv::countNonZero(cv::Mat(fa.bgr != fb.bgr).reshape(1)), 0);
  EXPECT_EQ(cv::countNonZero(fa.depth != fb.depth), 0);
  EXPECT_EQ(cv::countNonZero(fa.label != fb.label), 0);
  const RenderedFrame other = render_frame(a, frame_state(a, 2, 5), 10);
  EXPECT_GT(cv::countNonZero(fa.depth != other.depth), 100) << "another seed, other noise";
}

TEST(Render, KinectLikeDepth) {
  const Scene scene = test_scene("pot", 3, true);
  const RenderedFrame noisy = render_frame(scene, frame_state(scene, 1, 4), 2);
  Scene exact_scene = scene;
  exact_scene.capture.depth_noise = false;
  const RenderedFrame exact = render_frame(exact_scene, frame_state(scene, 1, 4), 2);
  int holes = 0, both = 0;
  double error = 0;
  for (int v = 0; v < noisy.depth.rows; ++v) {
    for (int u = 0; u < noisy.depth.cols; ++u) {
      const int n = noisy.depth.at<uint16_t>(v, u), e = exact.depth.at<uint16_t>(v, u);
      if (e > 0 && n == 0) ++holes;
      if (e > 0 && n > 0 && e < 1200) {
        ++both;
        error += std::abs(n - e);
      }
    }
  }
  EXPECT_GT(holes, 200) << "holes at depth edges, in the projector's shadow and on dark or shiny surfaces";
  ASSERT_GT(both, 10000);
  EXPECT_GT(error / both, 0.3) << "mm: noise and disparity quantisation";
  EXPECT_LT(error / both, 5.0) << "mm: Kinect v1 errors under 1.2 m are a few millimetres";
}

TEST(Scene, CameraLooksDownAtTheToolFromUmdLikeDistanceAndElevation) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const Scene scene = test_scene("knife", seed, true);
    const FrameState state = frame_state(scene, 1, 10);
    const Pose tool_in_camera = camera_from_tool(scene, state);
    const double distance = tool_in_camera.translation().norm();
    EXPECT_GT(distance, 0.45);
    EXPECT_LT(distance, 1.1);
    const Vec3 forward = scene.world_from_camera.linear().col(2);
    const double elevation = std::asin(-forward.z()) * 180 / kPi;
    EXPECT_GT(elevation, 25);
    EXPECT_LT(elevation, 75);
    EXPECT_NEAR(state.world_from_tool.translation().z(), scene.support_height, 1e-12) << "resting on the support";
    const RenderedFrame frame = render_frame(scene, state, 1);
    const double covered = cv::countNonZero(frame.label) / double(frame.label.total());
    EXPECT_GT(covered, 0.001);
    EXPECT_LT(covered, 0.15) << "a tool covers a few percent of a UMD frame";
  }
}

TEST(Scene, IntrinsicsScaleWithTheImage) {
  const CameraIntrinsics k;
  const CameraIntrinsics half = k.resized(320, 240);
  EXPECT_DOUBLE_EQ(half.fx, 262.5);
  EXPECT_DOUBLE_EQ(half.cx, 159.5);
  EXPECT_DOUBLE_EQ(half.cy, 119.5);
}

}  // namespace
}  // namespace affctx::sim
