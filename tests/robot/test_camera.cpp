// robot/camera: back-projection against points worked out by hand, the projection round trip, the base frame, the
// default eye-to-hand pose, the YAML section (and its errors naming the key) and the scene JSON's camera.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "robot/camera.h"
#include "sim/scene_json.h"

namespace affctx::arm {
namespace {

using Eigen::Vector3d;

// Kinect intrinsics: fx = fy = 525, cx = 319.5, cy = 239.5; X = (u - cx) z / fx, Y = (v - cy) z / fy, Z = z.
TEST(Camera, BackProjectsHandComputedPixels) {
  const Camera camera;
  // The principal point at 1 m: straight ahead.
  EXPECT_TRUE(camera.back_project(319.5, 239.5, 1000).isApprox(Vector3d(0, 0, 1), 1e-12));
  // 125 px right of the centre at 840 mm: 125 * 0.84 / 525 = 0.2 m.
  EXPECT_TRUE(camera.back_project(444.5, 239.5, 840).isApprox(Vector3d(0.2, 0, 0.84), 1e-12));
  // The top-left pixel at 1050 mm: -319.5 * 1.05 / 525 = -0.639, -239.5 * 1.05 / 525 = -0.479.
  EXPECT_TRUE(camera.back_project(0, 0, 1050).isApprox(Vector3d(-0.639, -0.479, 1.05), 1e-12));
  // 52.5 px below the centre at 600 mm: 52.5 * 0.6 / 525 = 0.06 m; depth is z, not the ray's length.
  const Vector3d p = camera.back_project(319.5, 292, 600);
  EXPECT_NEAR(p.y(), 0.06, 1e-12);
  EXPECT_DOUBLE_EQ(p.z(), 0.6);
}

TEST(Camera, ProjectionInvertsBackProjection) {
  Camera camera;
  camera.intrinsics = {580, 570, 321.2, 238.7};
  for (double u : {0.0, 17.0, 320.0, 639.0})
    for (double v : {0.0, 101.0, 479.0})
      for (double z : {450.0, 1234.0}) {
        const auto uv = camera.project(camera.back_project(u, v, z));
        ASSERT_TRUE(uv.has_value());
        EXPECT_NEAR(uv->x(), u, 1e-9);
        EXPECT_NEAR(uv->y(), v, 1e-9);
      }
  EXPECT_FALSE(camera.project(Vector3d(0.1, 0.1, 0)).has_value()) << "a point in the camera's plane";
  EXPECT_FALSE(camera.project(Vector3d(0.1, 0.1, -1)).has_value()) << "a point behind the camera";
}

// A camera 0.5 m above the base's (0.1, -0.2) looking straight down: rpy (pi, 0, -pi/2) takes the camera's x to
// the base's -y, its y to -x and its z (forward) to -z.
TEST(Camera, TransformsPointsToTheBaseFrame) {
  Camera camera;
  camera.base_from_camera.linear() = rotation_from_rpy(M_PI, 0, -M_PI / 2);
  camera.base_from_camera.translation() = Vector3d(0.1, -0.2, 0.5);
  const Eigen::Matrix3d r = camera.base_from_camera.linear();
  EXPECT_TRUE(r.col(0).isApprox(Vector3d(0, -1, 0), 1e-12));
  EXPECT_TRUE(r.col(1).isApprox(Vector3d(-1, 0, 0), 1e-12));
  EXPECT_TRUE(r.col(2).isApprox(Vector3d(0, 0, -1), 1e-12));
  // (444.5, 239.5) at 840 mm is (0.2, 0, 0.84) in the camera: base (0.1, -0.2 - 0.2, 0.5 - 0.84).
  EXPECT_TRUE(camera.back_project_to_base(444.5, 239.5, 840).isApprox(Vector3d(0.1, -0.4, -0.34), 1e-12));
  const auto uv = camera.project_from_base(Vector3d(0.1, -0.4, -0.34));
  ASSERT_TRUE(uv.has_value());
  EXPECT_NEAR(uv->x(), 444.5, 1e-9);
  EXPECT_NEAR(uv->y(), 239.5, 1e-9);
}

TEST(Camera, ResizedKeepsEveryRay) {
  Camera camera;
  const Camera half = camera.resized(320, 240);
  EXPECT_DOUBLE_EQ(half.intrinsics.fx, 262.5);
  EXPECT_DOUBLE_EQ(half.intrinsics.cx, 159.5);  // (319.5 + 0.5) / 2 - 0.5
  EXPECT_DOUBLE_EQ(half.intrinsics.cy, 119.5);
  EXPECT_EQ(half.intrinsics.width, 320);
  // Pixel u at 640 covers [u - 0.5, u + 0.5]; at 320 that is centred on (u + 0.5) / 2 - 0.5.
  const Vector3d ray = camera.back_project(100, 50, 1000);
  const Vector3d same = half.back_project((100 + 0.5) / 2 - 0.5, (50 + 0.5) / 2 - 0.5, 1000);
  EXPECT_TRUE(ray.isApprox(same, 1e-12));
  EXPECT_THROW(camera.resized(0, 240), std::invalid_argument);
}

TEST(Camera, LookAtPutsTheTargetInTheImageCentreLevel) {
  const Vector3d eye(1.0, 0.3, 0.6), target(0.4, -0.1, 0.02);
  Camera camera;
  camera.base_from_camera = look_at(eye, target);
  const auto uv = camera.project_from_base(target);
  ASSERT_TRUE(uv.has_value());
  EXPECT_NEAR(uv->x(), 319.5, 1e-9);
  EXPECT_NEAR(uv->y(), 239.5, 1e-9);
  const Eigen::Matrix3d r = camera.base_from_camera.linear();
  EXPECT_NEAR(r.col(0).z(), 0, 1e-12) << "no roll: the image's x axis is horizontal";
  EXPECT_LT(r.col(1).z(), 0) << "down the image is down in the world";
  EXPECT_NEAR(r.determinant(), 1, 1e-12);
  EXPECT_THROW(look_at(eye, eye), std::invalid_argument);
  EXPECT_THROW(look_at(Vector3d(0.5, 0, 1), Vector3d(0.5, 0, 0)), std::invalid_argument) << "straight down, up = z";
  EXPECT_NO_THROW(look_at(Vector3d(0.5, 0, 1), Vector3d(0.5, 0, 0), Vector3d::UnitX()));
}

TEST(Camera, DefaultPoseLooksAtTheWorkspaceFromAcrossTheTable) {
  const Eigen::Isometry3d pose = default_base_from_camera();
  const Vector3d workspace(0.5, 0, 0);
  EXPECT_NEAR((pose.translation() - workspace).norm(), 0.75, 1e-12);
  EXPECT_TRUE(pose.translation().isApprox(Vector3d(0.98209, 0, 0.57453), 1e-4));
  const Vector3d forward = pose.linear().col(2);
  EXPECT_NEAR(std::asin(-forward.z()) * 180 / M_PI, 50, 1e-9) << "elevation above the table";
  EXPECT_TRUE(forward.isApprox((workspace - pose.translation()).normalized(), 1e-12));
}

YAML::Node yaml(const std::string& text) { return YAML::Load(text); }

TEST(ParseCamera, EmptySectionGivesKinectAndTheDefaultPose) {
  for (const char* text : {"~", "{}"}) {
    const Camera camera = parse_camera(yaml(text), "robot.yaml");
    EXPECT_EQ(camera.intrinsics.width, 640);
    EXPECT_EQ(camera.intrinsics.height, 480);
    EXPECT_DOUBLE_EQ(camera.intrinsics.fx, 525);
    EXPECT_DOUBLE_EQ(camera.intrinsics.cy, 239.5);
    EXPECT_TRUE(camera.base_from_camera.isApprox(default_base_from_camera()));
  }
  EXPECT_TRUE(parse_camera(YAML::Node(), "robot.yaml").base_from_camera.isApprox(default_base_from_camera()))
      << "an absent section";
}

TEST(ParseCamera, ReadsIntrinsicsAndEachPoseForm) {
  const Camera a =
      parse_camera(yaml("{width: 320, height: 240, fx: 300, "
                        "base_from_camera: {translation: [0.1, 0.2, 0.3], rotation_rpy: [0.1, -0.2, 0.3]}}"),
                   "robot.yaml");
  EXPECT_EQ(a.intrinsics.width, 320);
  EXPECT_DOUBLE_EQ(a.intrinsics.fx, 300);
  EXPECT_DOUBLE_EQ(a.intrinsics.fy, 262.5) << "the Kinect's, scaled to 320x240";
  EXPECT_DOUBLE_EQ(a.intrinsics.cx, 159.5);
  EXPECT_TRUE(a.base_from_camera.translation().isApprox(Vector3d(0.1, 0.2, 0.3)));
  EXPECT_TRUE(a.base_from_camera.linear().isApprox(rotation_from_rpy(0.1, -0.2, 0.3)));

  const Camera b = parse_camera(yaml("base_from_camera:\n  matrix: [[0, -1, 0, 0.5], [-1, 0, 0, 0.1], "
                                     "[0, 0, -1, 0.9], [0, 0, 0, 1]]\n"),
                                "robot.yaml");
  EXPECT_TRUE(b.base_from_camera.linear().col(2).isApprox(Vector3d(0, 0, -1)));
  EXPECT_TRUE(b.base_from_camera.translation().isApprox(Vector3d(0.5, 0.1, 0.9)));

  const Camera c =
      parse_camera(yaml("base_from_camera: {eye: [1.0, 0.3, 0.6], target: [0.4, -0.1, 0.02]}"), "robot.yaml");
  EXPECT_TRUE(c.base_from_camera.isApprox(look_at(Vector3d(1.0, 0.3, 0.6), Vector3d(0.4, -0.1, 0.02))));
  const Camera d =
      parse_camera(yaml("base_from_camera: {eye: [0.5, 0, 1], target: [0.5, 0, 0], up: [1, 0, 0]}"), "robot.yaml");
  EXPECT_TRUE(d.base_from_camera.linear().col(2).isApprox(Vector3d(0, 0, -1)));
}

// Each error names the file given as `where` and the key, so a user knows what to fix.
void expect_error(const std::string& text, const std::string& key) {
  try {
    parse_camera(yaml(text), "cell.yaml");
    ADD_FAILURE() << "no error for: " << text;
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cell.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find(key), std::string::npos) << "expected the key " << key << " in: " << what;
  }
}

TEST(ParseCamera, ErrorsNameTheKey) {
  expect_error("{fxx: 500}", "camera.fxx");
  expect_error("{fx: -5}", "camera.fx");
  expect_error("{fy: fast}", "camera.fy");
  expect_error("{width: 64.5}", "camera.width");
  expect_error("[1, 2]", "camera");
  expect_error("{base_from_camera: {translation: [1, 2]}}", "camera.base_from_camera.translation");
  expect_error("{base_from_camera: {translation: [1, 2, x]}}", "camera.base_from_camera.translation[2]");
  expect_error("{base_from_camera: {rotation: [0, 0, 0]}}", "camera.base_from_camera.rotation");
  expect_error("{base_from_camera: {translation: [0, 0, 1], eye: [1, 1, 1]}}", "camera.base_from_camera");
  expect_error("{base_from_camera: {eye: [1, 1, 1]}}", "camera.base_from_camera");
  expect_error("{base_from_camera: {eye: [0, 0, 1], target: [0, 0, 0]}}", "camera.base_from_camera");
  expect_error("{base_from_camera: {matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}}", "camera.base_from_camera.matrix");
  expect_error("{base_from_camera: {matrix: [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}}",
               "camera.base_from_camera.matrix");
  expect_error("{base_from_camera: {matrix: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]}}",
               "camera.base_from_camera.matrix");
}

TEST(ParseCamera, ErrorCarriesTheLine) {
  try {
    parse_camera(yaml("width: 640\nheight: 480\nfx: -1\n"), "cell.yaml");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}

nlohmann::json scene_with_camera(const Eigen::Isometry3d& world_from_camera) {
  nlohmann::json j;
  j["image"] = {{"width", 320}, {"height", 240}};
  j["camera"] = {{"fx", 262.5},
                 {"fy", 262.5},
                 {"cx", 159.5},
                 {"cy", 119.5},
                 {"world_from_camera", pose_to_json(world_from_camera)}};
  return j;
}

TEST(CameraFromScene, PlacesTheScenesCameraInTheBaseFrame) {
  const Eigen::Isometry3d world_from_camera = look_at(Vector3d(0.3, -0.6, 0.7), Vector3d(0, 0, 0));
  Eigen::Isometry3d world_from_base = Eigen::Isometry3d::Identity();
  world_from_base.translation() = Vector3d(-0.4, 0.1, 0);
  world_from_base.linear() = rotation_from_rpy(0, 0, 0.5);
  const nlohmann::json scene = nlohmann::json::parse(scene_with_camera(world_from_camera).dump());
  const Camera camera = camera_from_scene(scene, world_from_base);
  EXPECT_EQ(camera.intrinsics.width, 320);
  EXPECT_DOUBLE_EQ(camera.intrinsics.cx, 159.5);
  // A pixel's point in the base frame is where the world point lies seen from the base.
  const Vector3d p_camera = camera.back_project(40, 200, 812);
  EXPECT_TRUE((world_from_base * camera.base_from_camera * p_camera).isApprox(world_from_camera * p_camera, 1e-12));

  nlohmann::json broken = scene;
  broken["camera"].erase("fx");
  try {
    camera_from_scene(broken, world_from_base);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("camera.fx"), std::string::npos) << e.what();
  }
  broken = scene;
  broken["camera"]["world_from_camera"] = {1, 2, 3};
  EXPECT_THROW(camera_from_scene(broken, world_from_base), std::invalid_argument);
}

}  // namespace
}  // namespace affctx::arm
