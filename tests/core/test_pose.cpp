// core/pose.h and core/camera_intrinsics.h: the one reader of rigid poses (what it accepts, snaps, refuses and how
// it says so) and the one resize rule of intrinsics.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/camera_intrinsics.h"
#include "core/pose.h"
#include "core/rotation.h"

namespace affctx {
namespace {

std::string error_of(const nlohmann::json& j) {
  try {
    pose_from_json(j, "scene.json: camera.world_from_camera");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted " << j.dump();
  return "";
}

Pose some_pose() {
  Pose p = Pose::Identity();
  p.linear() = rotation_from_rpy(0.3, -0.2, 1.1);
  p.translation() = Eigen::Vector3d(0.5, -0.25, 1.5);
  return p;
}

TEST(Pose, JsonRoundTripIsExact) {
  const Pose p = some_pose();
  const Pose back = pose_from_json(nlohmann::json::parse(pose_to_json(p).dump()));
  EXPECT_EQ((back.matrix() - p.matrix()).cwiseAbs().maxCoeff(), 0.0) << "an orthonormal rotation is kept bit for bit";
}

TEST(Pose, SixteenNumbersInARowReadAsFourRows) {
  const Pose p = some_pose();
  nlohmann::json flat = nlohmann::json::array();
  for (const auto& row : pose_to_json(p))
    for (const auto& v : row) flat.push_back(v);
  ASSERT_EQ(flat.size(), 16u);
  EXPECT_TRUE(pose_from_json(flat).isApprox(p, 1e-15));
}

TEST(Pose, ThreeDecimalsAreSnappedOntoTheNearestRotation) {
  // A rotation of 45 degrees about z typed with three decimals: R^T R - I is about 1e-4 off.
  const nlohmann::json typed = {{0.707, -0.707, 0, 0.1}, {0.707, 0.707, 0, 0.2}, {0, 0, 1, 0.3}, {0, 0, 0, 1}};
  const Pose p = pose_from_json(typed);
  const Eigen::Matrix3d r = p.linear();
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(std::atan2(r(1, 0), r(0, 0)), M_PI / 4, 1e-9);
  EXPECT_EQ(p.translation(), Eigen::Vector3d(0.1, 0.2, 0.3));
}

TEST(Pose, RefusesWhatIsNotRigidAndNamesWhereAndWhy) {
  const std::string scaled = error_of({{2, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}});
  EXPECT_NE(scaled.find("scene.json: camera.world_from_camera: not a rigid transform: the rotation part is not "
                        "orthonormal"),
            std::string::npos)
      << scaled;
  EXPECT_NE(error_of({{-1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}).find("is a reflection"),
            std::string::npos);
  EXPECT_NE(error_of({{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 1, 1}}).find("the last row must be 0 0 0 1"),
            std::string::npos);
  EXPECT_NE(error_of({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}).find("expected a 4x4 row-major matrix"), std::string::npos);
  EXPECT_NE(error_of({{1, 0, 0, "x"}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}).find("[0][3]: expected a number"),
            std::string::npos);
  // Just outside the tolerance: 0.99 on the diagonal is 2% off, far more than typing rounds.
  EXPECT_NE(error_of({{0.99, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}).find("not orthonormal"),
            std::string::npos);
}

TEST(Pose, PointsRoundTripAndBadOnesAreNamed) {
  const Eigen::Vector3d v(1.5, -2.25, 1e-3);
  EXPECT_EQ(vec3_from_json(vec3_to_json(v), "p"), v);
  try {
    vec3_from_json({1, 2}, "state.json: objects[0].position");
    FAIL() << "two numbers accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("state.json: objects[0].position: expected [x, y, z]"), std::string::npos)
        << e.what();
  }
}

TEST(CameraIntrinsics, ResizingKeepsPixelCentresAndTheImageCentre) {
  const CameraIntrinsics kinect;
  const CameraIntrinsics quarter = kinect.resized(160, 120);
  EXPECT_DOUBLE_EQ(quarter.fx, 131.25);
  EXPECT_DOUBLE_EQ(quarter.fy, 131.25);
  EXPECT_DOUBLE_EQ(quarter.cx, 79.5);  // (319.5 + 0.5) / 4 - 0.5: the centre of a 160-wide image
  EXPECT_DOUBLE_EQ(quarter.cy, 59.5);
  EXPECT_EQ(quarter.width, 160);
  EXPECT_EQ(quarter.height, 120);
  const CameraIntrinsics back = quarter.resized(640, 480);
  EXPECT_DOUBLE_EQ(back.fx, kinect.fx);
  EXPECT_DOUBLE_EQ(back.cx, kinect.cx);
  EXPECT_DOUBLE_EQ(back.cy, kinect.cy);
  EXPECT_THROW(kinect.resized(0, 480), std::invalid_argument);
}

}  // namespace
}  // namespace affctx
