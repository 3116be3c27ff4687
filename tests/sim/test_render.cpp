// The renderer (sim/render.h) and the turntable scenes it renders (sim/scene.h): exact depth, labels, ranks, part
// and tool indices on a hand-made view with the nearest surface winning, byte-identical frames for a seed with the
// seed moving only the noise, and make_scene's options, determinism and frame states.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/random.h"
#include "sim/model_kit.h"
#include "sim/render.h"
#include "sim/scene.h"
#include "sim/tool_model.h"

namespace affctx::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

int differing(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return -1;
  cv::Mat diff = a != b;
  return cv::countNonZero(diff.reshape(1));
}

void expect_identical(const RenderedFrame& a, const RenderedFrame& b, const std::string& what) {
  EXPECT_EQ(differing(a.bgr, b.bgr), 0) << what << ": colour";
  EXPECT_EQ(differing(a.depth, b.depth), 0) << what << ": depth";
  EXPECT_EQ(differing(a.label, b.label), 0) << what << ": labels";
  EXPECT_EQ(differing(a.part, b.part), 0) << what << ": parts";
  EXPECT_EQ(differing(a.tool, b.tool), 0) << what << ": tools";
  ASSERT_EQ(a.ranks.size(), 7u);
  ASSERT_EQ(b.ranks.size(), 7u);
  for (int k = 0; k < 7; ++k) EXPECT_EQ(differing(a.ranks[k], b.ranks[k]), 0) << what << ": ranks " << k;
}

ToolPart box_part(const std::string& name, const Vec3& half, const Vec3& centre, int affordance,
                  std::initializer_list<std::pair<int, int>> secondary) {
  Material m;
  m.albedo = Vec3(0.6, 0.5, 0.4);
  return kit::part(name, box(half), kit::at(centre), affordance, kit::ranks_of(affordance, secondary), m);
}

// A camera 1 m above the origin looking straight down (image x along world +x, image y along world -y).
RenderView top_down_view() {
  RenderView view;
  view.intrinsics = CameraIntrinsics().resized(160, 120);
  view.world_from_camera.linear().col(0) = Vec3::UnitX();
  view.world_from_camera.linear().col(1) = -Vec3::UnitY();
  view.world_from_camera.linear().col(2) = -Vec3::UnitZ();
  view.world_from_camera.translation() = Vec3(0, 0, 1);
  view.capture.depth_noise = false;
  return view;
}

// A 20 x 16 cm plate (support) on the ground, and 30 cm above its middle a 4 cm block (pound) with a 2 cm block
// (grasp) beside it.
struct TwoTools {
  ToolModel plate, blocks;
  TwoTools() {
    plate.parts.push_back(box_part("plate", Vec3(0.1, 0.08, 0.01), Vec3(0, 0, 0.01), kSupport, {{kScoop, 2}}));
    blocks.parts.push_back(box_part("head", Vec3(0.02, 0.02, 0.01), Vec3(0, 0, 0.31), kPound, {{kSupport, 2}}));
    blocks.parts.push_back(box_part("knob", Vec3(0.01, 0.01, 0.01), Vec3(0.06, 0, 0.31), kGrasp, {{kWrapGrasp, 3}}));
  }
};

TEST(Render, HandMadeViewHasExactDepthLabelsAndIndices) {
  const TwoTools t;
  RenderView view = top_down_view();
  view.tools.push_back({&t.plate, Pose::Identity()});
  view.tools.push_back({&t.blocks, Pose::Identity()});
  const RenderedFrame f = render_view(view, 1);
  ASSERT_EQ(f.bgr.type(), CV_8UC3);
  ASSERT_EQ(f.depth.type(), CV_16U);
  ASSERT_EQ(f.label.type(), CV_8U);
  ASSERT_EQ(f.part.type(), CV_16S);
  ASSERT_EQ(f.tool.type(), CV_16S);
  ASSERT_EQ(f.bgr.cols, 160);
  ASSERT_EQ(f.bgr.rows, 120);
  // The head, straight below the camera: its top 68 cm away.
  EXPECT_EQ(f.tool.at<int16_t>(60, 80), 1) << "the nearer tool wins";
  EXPECT_EQ(f.part.at<int16_t>(60, 80), 0);
  EXPECT_EQ(f.label.at<uint8_t>(60, 80), kPound);
  EXPECT_EQ(f.depth.at<uint16_t>(60, 80), 680);
  EXPECT_EQ(f.ranks[kPound - 1].at<uint8_t>(60, 80), 1);
  EXPECT_EQ(f.ranks[kSupport - 1].at<uint8_t>(60, 80), 2);
  EXPECT_EQ(f.ranks[kScoop - 1].at<uint8_t>(60, 80), 0);
  // The knob, 6 cm along +x: column 79.5 + 131.25 * 0.06 / 0.68.
  EXPECT_EQ(f.tool.at<int16_t>(60, 91), 1);
  EXPECT_EQ(f.part.at<int16_t>(60, 91), 1);
  EXPECT_EQ(f.label.at<uint8_t>(60, 91), kGrasp);
  EXPECT_EQ(f.depth.at<uint16_t>(60, 91), 680);
  EXPECT_EQ(f.ranks[kWrapGrasp - 1].at<uint8_t>(60, 91), 3);
  // The plate at (-0.07, 0.05): 98 cm away.
  EXPECT_EQ(f.tool.at<int16_t>(53, 70), 0);
  EXPECT_EQ(f.part.at<int16_t>(53, 70), 0);
  EXPECT_EQ(f.label.at<uint8_t>(53, 70), kSupport);
  EXPECT_EQ(f.depth.at<uint16_t>(53, 70), 980);
  EXPECT_EQ(f.ranks[kScoop - 1].at<uint8_t>(53, 70), 2);
  // Nothing at the corner: no solids, so no depth either.
  EXPECT_EQ(f.tool.at<int16_t>(0, 0), -1);
  EXPECT_EQ(f.part.at<int16_t>(0, 0), -1);
  EXPECT_EQ(f.label.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(f.depth.at<uint16_t>(0, 0), 0);
  int plate = 0, blocks = 0;
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) {
      const int tool = f.tool.at<int16_t>(v, u), part = f.part.at<int16_t>(v, u), label = f.label.at<uint8_t>(v, u);
      const int depth = f.depth.at<uint16_t>(v, u);
      ASSERT_EQ(tool < 0, part < 0) << u << "," << v;
      ASSERT_EQ(tool < 0, label == 0) << u << "," << v;
      ASSERT_EQ(tool < 0, depth == 0) << u << "," << v << ": with no solids only the tools have depth";
      for (int k = 0; k < 7; ++k) {
        const int rank = f.ranks[k].at<uint8_t>(v, u);
        if (tool < 0) {
          ASSERT_EQ(rank, 0);
        } else {
          const ToolModel& m = tool == 0 ? t.plate : t.blocks;
          ASSERT_EQ(rank, m.parts[part].ranks[k]) << "the ranks of the part hit";
        }
      }
      if (tool == 0) {
        ++plate;
        EXPECT_GE(depth, 980);  // its top at 0.98 m, its sides down to the ground at 1 m
        EXPECT_LE(depth, 1000);
      } else if (tool == 1) {
        ++blocks;
        EXPECT_GE(depth, 680);
        EXPECT_LE(depth, 700);
      }
    }
  // Their projected areas: (0.2 x 0.16) and (0.04^2 + 0.02^2) m, at 131.25 px per metre of depth.
  EXPECT_NEAR(blocks, (0.04 * 0.04 + 0.02 * 0.02) * std::pow(131.25 / 0.68, 2), 25);
  EXPECT_NEAR(plate, 0.2 * 0.16 * std::pow(131.25 / 0.98, 2) - blocks, 40) << "the plate's top less what the blocks hide";
  // The order the tools are listed in does not matter: the same image with the indices swapped.
  RenderView swapped = view;
  std::swap(swapped.tools[0], swapped.tools[1]);
  const RenderedFrame g = render_view(swapped, 1);
  EXPECT_EQ(differing(f.label, g.label), 0);
  EXPECT_EQ(differing(f.depth, g.depth), 0);
  cv::Mat remapped;
  f.tool.copyTo(remapped);
  remapped.setTo(5, f.tool == 0);
  remapped.setTo(0, f.tool == 1);
  remapped.setTo(1, remapped == 5);
  EXPECT_EQ(differing(remapped, g.tool), 0);
}

Scene scene_of(const std::string& category, uint64_t seed, const SceneOptions& options) {
  Rng tool_rng(seed);
  const ToolModel tool = build_tool_model(category, tool_rng);
  Rng rng(seed + 1000);
  return make_scene(tool, category + "_01", options, rng);
}

SceneOptions small_options(bool noise) {
  SceneOptions options;
  options.intrinsics = CameraIntrinsics().resized(160, 120);
  options.depth_noise = noise;
  return options;
}

TEST(Render, FramesAreAFunctionOfSceneStateAndSeed) {
  const Scene scene = scene_of("mug", 4, small_options(true));
  const FrameState state = frame_state(scene, 2, 6);
  const RenderedFrame a = render_frame(scene, state, 3), b = render_frame(scene, state, 3);
  expect_identical(a, b, "the same seed");
  expect_identical(a, render_view(scene_view(scene, state), 3), "render_frame is render_view of scene_view");
  const RenderedFrame c = render_frame(scene_of("mug", 4, small_options(true)), state, 3);
  expect_identical(a, c, "a scene made again from the same seed");
  // Another seed: other sensor noise, the same geometry.
  const RenderedFrame d = render_frame(scene, state, 4);
  EXPECT_GT(differing(a.bgr, d.bgr), 160 * 120 * 3 / 4) << "colour noise everywhere";
  const int depth_pixels = cv::countNonZero(a.depth);
  ASSERT_GT(depth_pixels, 160 * 120 / 2);
  EXPECT_GT(differing(a.depth, d.depth), depth_pixels / 20) << "depth noise and holes";
  EXPECT_EQ(differing(a.label, d.label), 0);
  EXPECT_EQ(differing(a.part, d.part), 0);
  EXPECT_EQ(differing(a.tool, d.tool), 0);
  for (int k = 0; k < 7; ++k) EXPECT_EQ(differing(a.ranks[k], d.ranks[k]), 0);
  EXPECT_GT(cv::countNonZero(a.label), 20) << "the mug is in view";
  // Another frame turns the tool: other labels.
  const RenderedFrame e = render_frame(scene, frame_state(scene, 4, 6), 3);
  EXPECT_GT(differing(a.label, e.label), 5);
}

TEST(Render, WithoutDepthNoiseTheSeedOnlyMovesTheColourNoise) {
  const Scene scene = scene_of("hammer", 6, small_options(false));
  const FrameState state = frame_state(scene, 1, 4);
  const RenderedFrame a = render_frame(scene, state, 1), b = render_frame(scene, state, 2);
  EXPECT_EQ(differing(a.depth, b.depth), 0) << "exact depth";
  EXPECT_GT(differing(a.bgr, b.bgr), 160 * 120) << "colour noise";
  // Exact depth: every pixel that sees the set-up has depth (no holes), the tool's within the camera's range.
  const int seen = static_cast<int>(a.depth.total()) - cv::countNonZero(a.depth == 0);
  EXPECT_GT(seen, 160 * 120 * 9 / 10);
  double lo, hi;
  cv::minMaxLoc(a.depth, &lo, &hi, nullptr, nullptr, a.label > 0);
  EXPECT_GT(lo, 350) << "mm";
  EXPECT_LT(hi, 1100) << "mm";
}

TEST(Render, ExactPenumbraChangesNoGeometry) {
  const Scene scene = scene_of("knife", 8, small_options(false));
  RenderView view = scene_view(scene, frame_state(scene, 1, 4));
  EXPECT_FALSE(view.exact_penumbra) << "scene_view keeps the dataset's frames as they were";
  const RenderedFrame a = render_view(view, 5);
  view.exact_penumbra = true;
  const RenderedFrame b = render_view(view, 5);
  EXPECT_EQ(differing(a.label, b.label), 0);
  EXPECT_EQ(differing(a.depth, b.depth), 0);
  EXPECT_EQ(differing(a.part, b.part), 0);
}

// --- scenes -------------------------------------------------------------------------------------------------

TEST(Scene, SceneViewPlacesTheTurntableAtTheFrame) {
  SceneOptions options = small_options(true);
  options.p_box = 1;
  const Scene scene = scene_of("spoon", 3, options);
  const FrameState state = frame_state(scene, 5, 8);
  const RenderView view = scene_view(scene, state);
  ASSERT_EQ(view.solids.size(), scene.solids.size());
  for (size_t k = 0; k < scene.solids.size(); ++k) {
    EXPECT_EQ(view.solids[k].solid, &scene.solids[k]);
    const Pose expected = static_cast<int>(k) == scene.turntable ? state.world_from_turntable * scene.solids[k].pose
                                                                 : scene.solids[k].pose;
    EXPECT_TRUE(view.solids[k].world_from_solid.isApprox(expected, 1e-15)) << scene.solids[k].name;
  }
  ASSERT_EQ(view.tools.size(), 1u);
  EXPECT_EQ(view.tools[0].tool, &scene.tool);
  EXPECT_TRUE(view.tools[0].world_from_tool.isApprox(state.world_from_tool, 0));
  EXPECT_TRUE(view.world_from_camera.isApprox(scene.world_from_camera, 0));
  EXPECT_EQ(view.capture.noise_sigma, scene.capture.noise_sigma);
  EXPECT_EQ(view.intrinsics.width, 160);
  EXPECT_TRUE(camera_from_tool(scene, state).isApprox(scene.world_from_camera.inverse() * state.world_from_tool, 1e-15));
}

TEST(Scene, MakeSceneIsAFunctionOfItsSeed) {
  const SceneOptions options = small_options(true);
  const Scene a = scene_of("cup", 9, options), b = scene_of("cup", 9, options), c = scene_of("cup", 10, options);
  EXPECT_TRUE(a.world_from_camera.isApprox(b.world_from_camera, 0));
  EXPECT_EQ(a.support_kind, b.support_kind);
  EXPECT_EQ(a.turn, b.turn);
  EXPECT_EQ(a.start_yaw, b.start_yaw);
  EXPECT_EQ(a.tool_offset, b.tool_offset);
  EXPECT_EQ(a.capture.light.position, b.capture.light.position);
  ASSERT_EQ(a.solids.size(), b.solids.size());
  for (size_t k = 0; k < a.solids.size(); ++k) {
    EXPECT_EQ(a.solids[k].name, b.solids[k].name);
    EXPECT_TRUE(a.solids[k].pose.isApprox(b.solids[k].pose, 0));
    EXPECT_EQ(a.solids[k].top.albedo, b.solids[k].top.albedo);
  }
  EXPECT_EQ(a.tool_name, "cup_01");
  EXPECT_FALSE(a.world_from_camera.isApprox(c.world_from_camera, 1e-6)) << "another seed, another camera";
}

TEST(Scene, OptionsAreHonoured) {
  SceneOptions options = small_options(false);
  options.elevation_deg = {45, 45};
  options.distance_m = {0.7, 0.7};
  options.roll_deg = {0, 0};
  options.look_jitter_m = 0;
  options.turn_deg = {300, 300};
  options.distractors = {0, 0};
  options.textures = false;
  options.random_lighting = false;
  for (const std::string support : {"box", "plate", "table"}) {
    options.p_box = support == "box" ? 1 : 0;
    options.p_plate = support == "plate" ? 1 : 0;
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      const Scene s = scene_of("knife", seed, options);
      const std::string what = support + " " + std::to_string(seed);
      EXPECT_EQ(s.support_kind, support) << what;
      std::map<std::string, int> names;
      for (const Solid& solid : s.solids) {
        ++names[solid.name];
        EXPECT_EQ(solid.top.texture, Texture::kPlain) << what << " " << solid.name;
        EXPECT_EQ(solid.side.texture, Texture::kPlain) << what << " " << solid.name;
        EXPECT_FALSE(solid.markers) << what;
      }
      EXPECT_EQ(names.count("distractor"), 0u) << what;
      EXPECT_EQ(names["table"], 1) << what;
      EXPECT_EQ(names["floor"], 1) << what;
      EXPECT_GE(names["wall"], 1) << what;
      if (support == "table") {
        EXPECT_EQ(s.turntable, -1) << what;
        EXPECT_EQ(names.count("turntable"), 0u) << what;
        EXPECT_EQ(s.support_height, 0) << what;
      } else {
        ASSERT_EQ(s.turntable, 0) << what;
        const Solid& t = s.solids[0];
        EXPECT_EQ(t.name, "turntable");
        EXPECT_EQ(t.kind, support == "box" ? Solid::Kind::kBox : Solid::Kind::kCylinder) << what;
        const double half = support == "box" ? t.half_extents.z() : t.half_height;
        EXPECT_NEAR(s.support_height, 2 * half, 1e-15) << what << ": the tool rests on its top";
        EXPECT_NEAR(t.pose.translation().z(), half, 1e-15) << what << ": standing on the table";
      }
      // The camera: 0.7 m from the point 2 cm above the tool's place on the support, 45 degrees up, no roll.
      const Vec3 look(s.tool_offset.x(), s.tool_offset.y(), s.support_height + 0.02);
      const Vec3 eye = s.world_from_camera.translation(), forward = s.world_from_camera.linear().col(2);
      EXPECT_NEAR((eye - look).norm(), 0.7, 1e-12) << what;
      EXPECT_LT((forward - (look - eye).normalized()).norm(), 1e-12) << what;
      EXPECT_NEAR(std::asin(-forward.z()) * 180 / kPi, 45, 1e-9) << what;
      EXPECT_NEAR(s.world_from_camera.linear().col(0).z(), 0, 1e-12) << what << ": no roll";
      EXPECT_TRUE((s.world_from_camera.linear().transpose() * s.world_from_camera.linear()).isIdentity(1e-12));
      EXPECT_NEAR(std::abs(s.turn), 300 * kPi / 180, 1e-12) << what;
      EXPECT_LT((s.capture.light.position - (eye + Vec3(0, 0, 0.6))).norm(), 1e-12) << what << ": the fixed lamp";
      EXPECT_EQ(s.capture.light.ambient, Vec3::Constant(0.3)) << what;
      EXPECT_FALSE(s.capture.depth_noise) << what;
      EXPECT_EQ(s.intrinsics.width, 160) << what;
    }
  }
}

TEST(Scene, DistractorsStayOffTheLineOfSight) {
  SceneOptions options = small_options(true);
  options.distractors = {4, 4};
  int count = 0;
  for (uint64_t seed = 1; seed <= 15; ++seed) {
    const Scene s = scene_of("bowl", seed, options);
    // The camera's azimuth: its line of sight runs horizontally against it.
    const Vec2 toward = -s.world_from_camera.linear().col(2).head<2>().normalized();
    double floor_z = 0;
    for (const Solid& solid : s.solids)
      if (solid.name == "floor") floor_z = solid.pose.translation().z();
    int here = 0;
    for (const Solid& solid : s.solids) {
      if (solid.name != "distractor") continue;
      ++here;
      const Vec3 c = solid.pose.translation();
      EXPECT_LT(c.head<2>().normalized().dot(toward), 0.3 + 1e-9) << "seed " << seed << ": in front of the tool";
      const double half = solid.kind == Solid::Kind::kBox        ? solid.half_extents.z()
                          : solid.kind == Solid::Kind::kCylinder ? solid.half_height
                                                                 : solid.radius;
      const double bottom = c.z() - half;
      EXPECT_TRUE(std::abs(bottom) < 1e-12 || std::abs(bottom - floor_z) < 1e-12)
          << "seed " << seed << ": resting on the table or the floor, not at z = " << bottom;
    }
    EXPECT_LE(here, 4);
    count += here;
  }
  EXPECT_GT(count, 30) << "most distractors find a place";
}

TEST(Scene, FrameStatesTurnTheToolWithTheTurntable) {
  SceneOptions options = small_options(true);
  options.p_box = 1;
  const Scene s = scene_of("shovel", 2, options);
  const int frames = 8;
  const FrameState first = frame_state(s, 1, frames);
  EXPECT_EQ(first.frame, 1);
  EXPECT_EQ(first.yaw, 0);
  EXPECT_LT((first.world_from_tool.translation() - Vec3(s.tool_offset.x(), s.tool_offset.y(), s.support_height)).norm(),
            1e-15);
  EXPECT_NEAR(std::atan2(first.world_from_tool.linear()(1, 0), first.world_from_tool.linear()(0, 0)),
              std::remainder(s.start_yaw, 2 * kPi), 1e-12);
  EXPECT_TRUE(first.world_from_turntable.isApprox(Pose::Identity(), 1e-15));
  const double radius = (first.world_from_tool.translation() - s.turntable_centre).head<2>().norm();
  for (int k = 2; k <= frames + 1; ++k) {
    const FrameState st = frame_state(s, k, frames);
    EXPECT_NEAR(st.yaw, s.turn * (k - 1) / frames, 1e-15);
    EXPECT_LT((st.world_from_turntable * s.turntable_centre - s.turntable_centre).norm(), 1e-12)
        << "turning about its centre";
    EXPECT_NEAR(std::atan2(st.world_from_turntable.linear()(1, 0), st.world_from_turntable.linear()(0, 0)),
                std::remainder(st.yaw, 2 * kPi), 1e-12);
    EXPECT_TRUE(st.world_from_tool.isApprox(st.world_from_turntable * first.world_from_tool, 1e-12))
        << "the tool turns with the turntable";
    EXPECT_NEAR((st.world_from_tool.translation() - s.turntable_centre).head<2>().norm(), radius, 1e-12);
    EXPECT_NEAR(st.world_from_tool.translation().z(), s.support_height, 1e-15);
  }
  EXPECT_TRUE(std::isfinite(frame_state(s, 3, 0).yaw)) << "no frames: no division by zero";
  SceneOptions bare = options;
  bare.p_box = 0;
  bare.p_plate = 0;
  const Scene table = scene_of("shovel", 2, bare);
  EXPECT_TRUE(frame_state(table, 3, 4).world_from_turntable.isApprox(Pose::Identity(), 0))
      << "no turntable solid: identity";
}

TEST(Scene, RangeDrawsWithinItsBounds) {
  Rng rng(3);
  const std::string before = rng.state();
  EXPECT_EQ((Range{2.5, 2.5}.draw(rng)), 2.5);
  EXPECT_EQ(rng.state(), before) << "a fixed range draws nothing";
  std::set<double> seen;
  for (int i = 0; i < 200; ++i) {
    const double x = Range{-1, 3}.draw(rng);
    EXPECT_GE(x, -1);
    EXPECT_LT(x, 3);
    seen.insert(std::floor(x));
  }
  EXPECT_EQ(seen.size(), 4u) << "spread over the range";
}

}  // namespace
}  // namespace affctx::sim
