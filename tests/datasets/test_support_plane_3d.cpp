// depth_mode table on rendered frames of the 3D world: the support plane found from the depth alone is the
// turntable box's top (not the table below it, the floor or the wall behind), as the scene JSON's truth says.
#include <gtest/gtest.h>

#include <cmath>

#include "datasets/preprocess.h"
#include "synth/synth_3d.h"
#include "datasets/umd_format.h"

namespace affctx::datasets {
namespace {

TEST(SupportPlane3d, IsTheTurntableBoxTopNotTheTableOrTheWall) {
  sim::SceneOptions options;
  options.p_box = 1;  // every scene on a turntable box, on a table, before a wall
  const std::vector<std::string> categories = {"knife", "mug", "hammer", "spoon", "saw", "bowl",
                                               "turner", "scissors", "ladle", "pot", "trowel", "mallet"};
  int right = 0;
  for (size_t c = 0; c < categories.size(); ++c) {
    const sim::Scene scene = synth_scene(categories[c], 1, 100 + c, options, kUmdWidth, kUmdHeight);
    ASSERT_EQ(scene.support_kind, "box");
    const RawFrame raw = render_scene_frame(scene, 1, 10, 7);
    cv::Mat depth_mm;
    raw.depth.convertTo(depth_mm, CV_32F);
    const SupportPlane plane = fit_support_plane(depth_mm, CameraIntrinsics{});
    ASSERT_TRUE(plane.found()) << categories[c];
    // The truth: the plane z = support height of the world, in camera coordinates (mm).
    const sim::Pose camera_from_world = scene.world_from_camera.inverse();
    const sim::Vec3 up = camera_from_world.linear() * sim::Vec3::UnitZ();
    const sim::Vec3 on_top = camera_from_world * sim::Vec3(0, 0, scene.support_height);
    const double offset_mm = -up.dot(on_top) * 1000;  // up . X + offset = 0 on the plane; up faces the camera
    const double angle_deg =
        std::acos(std::min(1.0, up.dot(sim::Vec3(plane.normal[0], plane.normal[1], plane.normal[2])))) * 180 / M_PI;
    const bool ok = angle_deg < 2 && std::abs(plane.offset_mm - offset_mm) < 5;
    right += ok;
    EXPECT_LT(angle_deg, 10) << categories[c] << ": not even near the box top's orientation";
    if (!ok)
      std::cout << categories[c] << ": fitted plane " << angle_deg << " degrees and "
                << plane.offset_mm - offset_mm << " mm off the box top\n";
  }
  EXPECT_GE(right, 11) << "of 12 frames with the box top found within 2 degrees and 5 mm";
}

}  // namespace
}  // namespace affctx::datasets
