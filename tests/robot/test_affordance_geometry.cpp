// robot/affordance_geometry on scenes with known answers: thin flat plates (bars, discs) floating at known heights
// above a table (z = 0 of the base), ray-cast exactly into a label map and a depth map (whole millimetres, as a
// Kinect's PNG). Centroid, axis, extents, heights and the targets are checked against the plates' geometry, from
// straight above and obliquely; then holes and outliers, and each status.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "robot/affordance_geometry.h"

namespace affctx::arm {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

struct Plate {
  enum class Shape { kBar, kDisc } shape = Shape::kBar;
  Vector2d centre = Vector2d::Zero();  // base x, y
  double yaw = 0;                      // kBar: the long side's direction
  double length = 0, width = 0;        // kBar: full sizes; kDisc: length = diameter, width = the hole's (a ring)
  double height = 0;                   // z of its top face
  int label = 1;
  Vector2d half = Vector2d::Zero();  // kDisc: when not zero, only the half on this side of the centre
  bool contains(const Vector2d& p) const {
    const Vector2d d = p - centre;
    if (shape == Shape::kDisc) return d.norm() <= length / 2 && d.norm() >= width / 2 && d.dot(half) >= 0;
    const Vector2d along(std::cos(yaw), std::sin(yaw));
    const Vector2d across(-along.y(), along.x());
    return std::abs(d.dot(along)) <= length / 2 && std::abs(d.dot(across)) <= width / 2;
  }
};

struct Frame {
  cv::Mat label, depth;
};

// Each pixel's ray meets the nearest plate top (or the table, label 0); depth is that point's camera z, rounded
// to whole millimetres. A plate's sides are not drawn: it is a top face floating at its height.
Frame render(const Camera& camera, const std::vector<Plate>& plates, bool table = true) {
  Frame f{cv::Mat::zeros(camera.intrinsics.height, camera.intrinsics.width, CV_8U), cv::Mat::zeros(camera.intrinsics.height, camera.intrinsics.width, CV_16U)};
  const Vector3d eye = camera.base_from_camera.translation();
  for (int v = 0; v < camera.intrinsics.height; ++v)
    for (int u = 0; u < camera.intrinsics.width; ++u) {
      const Vector3d ray = camera.base_from_camera.linear() * camera.back_project(u, v, 1000);  // z_camera = 1
      double best = table && ray.z() < 0 ? -eye.z() / ray.z() : 1e30;
      int label = 0;
      for (const Plate& plate : plates) {
        if (ray.z() >= 0) continue;
        const double t = (plate.height - eye.z()) / ray.z();
        const Vector3d hit = eye + t * ray;
        if (t > 0 && t < best && plate.contains(hit.head<2>())) {
          best = t;
          label = plate.label;
        }
      }
      if (best < 1e29) {
        f.depth.at<uint16_t>(v, u) = static_cast<uint16_t>(std::lround(best * 1000));  // t is camera z in metres
        f.label.at<uint8_t>(v, u) = static_cast<uint8_t>(label);
      }
    }
  return f;
}

// Straight down from 0.8 m above (0.5, 0, 0), the image's up side towards +x.
Camera top_down_camera() {
  Camera camera;
  camera.base_from_camera = look_at(Vector3d(0.5, 0, 0.8), Vector3d(0.5, 0, 0), Vector3d::UnitX());
  return camera;
}

cv::Rect whole(const Frame& f) { return {0, 0, f.label.cols, f.label.rows}; }

double angle_deg(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180 / M_PI;
}

Plate bar(Vector2d centre, double yaw, double length, double width, double height, int label) {
  Plate p;
  p.centre = centre;
  p.yaw = yaw;
  p.length = length;
  p.width = width;
  p.height = height;
  p.label = label;
  return p;
}

Plate disc(Vector2d centre, double diameter, double height, int label) {
  Plate p;
  p.shape = Plate::Shape::kDisc;
  p.centre = centre;
  p.length = diameter;
  p.height = height;
  p.label = label;
  return p;
}

// A 20 cm x 2 cm bar, 2 cm above the table, turned 30 degrees, seen from 0.8 m straight above: depth is flat over
// the bar (780 mm, 1.49 mm per pixel).
TEST(AffordanceGeometry, RotatedBarFromAbove) {
  const Camera camera = top_down_camera();
  const double yaw = 30 * M_PI / 180;
  const Vector2d centre(0.52, 0.03);
  const Frame f = render(camera, {bar(centre, yaw, 0.20, 0.02, 0.02, affctx::kGrasp)});
  const ObjectGeometry object = object_geometry({whole(f)}, f.label, f.depth, camera);
  const AffordanceGeometry& g = object[affctx::kGrasp];
  ASSERT_TRUE(g.ok()) << g.message;
  EXPECT_EQ(g.pixels, cv::countNonZero(f.label == affctx::kGrasp));
  EXPECT_EQ(g.points, g.pixels);
  EXPECT_EQ(g.missing_depth + g.outliers, 0);
  EXPECT_LT((g.centroid - Vector3d(centre.x(), centre.y(), 0.02)).norm(), 0.001);
  ASSERT_EQ(g.axis_status, GeometryStatus::kOk);
  EXPECT_LT(angle_deg(g.axis, Vector3d(std::cos(yaw), std::sin(yaw), 0)), 1.0);
  EXPECT_GE(g.axis.x(), 0);
  EXPECT_NEAR(g.axis.z(), 0, 1e-12);
  EXPECT_LT(angle_deg(g.axis_3d, g.axis), 1.0);
  EXPECT_NEAR(g.extent_along, 0.20, 0.003);  // pixel centres: up to one pixel short of the true size
  EXPECT_NEAR(g.extent_across, 0.02, 0.003);
  EXPECT_LT(g.spread_ratio, 0.02);
  EXPECT_NEAR((g.segment_end - g.segment_start).norm(), 0.20, 0.003);
  // The table around the bar: found, level, 2 cm below the bar.
  ASSERT_TRUE(object.table.found);
  EXPECT_LT(object.table.tilt_deg, 0.5);
  ASSERT_EQ(g.height_status, GeometryStatus::kOk);
  EXPECT_NEAR(g.height_centroid, 0.02, 0.001);
  EXPECT_NEAR(g.height_top, 0.02, 0.001);
  EXPECT_NEAR(g.top_z, 0.02, 0.001);
  // The paper's line fit on the pixels: from straight above the image shows the bar's own angle.
  const Eigen::Matrix3d r = camera.base_from_camera.linear();
  const Vector3d pixel_axis_in_base = r * Vector3d(g.pixel_axis.x(), g.pixel_axis.y(), 0);
  EXPECT_LT(angle_deg(pixel_axis_in_base, g.axis), 1.0);
}

// From the default eye-to-hand pose (0.75 m, 50 degrees up) the image angle of a bar is not its angle on the table;
// the axis in the base frame is, whatever the bar's direction.
TEST(AffordanceGeometry, AxisInTheBaseFrameUnderAnObliqueView) {
  Camera camera;
  camera.base_from_camera = default_base_from_camera();
  for (const double yaw_deg : {0.0, 35.0, 70.0, 90.0, 125.0}) {
    const double yaw = yaw_deg * M_PI / 180;
    const Vector2d centre(0.5, 0.02);
    const Frame f = render(camera, {bar(centre, yaw, 0.12, 0.025, 0.015, affctx::kGrasp)});
    const ObjectGeometry object = object_geometry({whole(f)}, f.label, f.depth, camera);
    const AffordanceGeometry& g = object[affctx::kGrasp];
    ASSERT_TRUE(g.ok()) << g.message;
    ASSERT_EQ(g.axis_status, GeometryStatus::kOk) << yaw_deg;
    const Vector3d truth(std::cos(yaw), std::sin(yaw), 0);
    EXPECT_LT(angle_deg(g.axis, truth), 1.0) << yaw_deg;
    EXPECT_NEAR(g.extent_along, 0.12, 0.004) << yaw_deg;
    EXPECT_NEAR(g.extent_across, 0.025, 0.004) << yaw_deg;
    // The mean of the pixels' points leans towards the camera, where a pixel covers less of the table: by about
    // L^2 / 4 times the relative change of depth along the bar (3 mm for 12 cm along the line of sight).
    const Vector3d offset = g.centroid - Vector3d(centre.x(), centre.y(), 0.015);
    EXPECT_LT(std::abs(offset.dot(Vector3d(-truth.y(), truth.x(), 0))), 0.001) << yaw_deg << ": across the bar";
    EXPECT_LT(offset.norm(), 0.004) << yaw_deg;
    EXPECT_NEAR(g.height_centroid, 0.015, 0.001) << yaw_deg;
  }
}

TEST(AffordanceGeometry, HolesAndOutliersAreDroppedAndCounted) {
  const Camera camera = top_down_camera();
  const Vector2d centre(0.48, -0.02);
  const double yaw = -0.4;
  Frame f = render(camera, {bar(centre, yaw, 0.15, 0.03, 0.03, affctx::kGrasp)});
  int holes = 0, outliers = 0, k = 0;
  for (int v = 0; v < f.label.rows; ++v)
    for (int u = 0; u < f.label.cols; ++u) {
      if (f.label.at<uint8_t>(v, u) != affctx::kGrasp) continue;
      ++k;
      if (k % 17 == 0) {
        f.depth.at<uint16_t>(v, u) = 0;
        ++holes;
      } else if (k % 23 == 0) {
        f.depth.at<uint16_t>(v, u) = static_cast<uint16_t>(k % 2 ? 420 : 1900);  // flying pixels, the wall
        ++outliers;
      }
    }
  const ObjectGeometry object = object_geometry({whole(f)}, f.label, f.depth, camera);
  const AffordanceGeometry& g = object[affctx::kGrasp];
  ASSERT_TRUE(g.ok()) << g.message;
  EXPECT_EQ(g.missing_depth, holes);
  EXPECT_EQ(g.outliers, outliers);
  EXPECT_EQ(g.points, g.pixels - holes - outliers);
  EXPECT_LT((g.centroid - Vector3d(centre.x(), centre.y(), 0.03)).norm(), 0.001);
  EXPECT_LT(angle_deg(g.axis, Vector3d(std::cos(yaw), std::sin(yaw), 0)), 1.0);
  EXPECT_NEAR(g.extent_along, 0.15, 0.003);
  EXPECT_NEAR(g.height_top, 0.03, 0.001);
}

TEST(AffordanceGeometry, StatusSaysWhy) {
  const Camera camera = top_down_camera();
  const Frame f = render(camera, {disc(Vector2d(0.5, 0), 0.08, 0.05, affctx::kContain),
                                  bar(Vector2d(0.45, 0.1), 0.3, 0.1, 0.02, 0.02, affctx::kGrasp)});
  const ObjectGeometry object = object_geometry({whole(f)}, f.label, f.depth, camera);

  const AffordanceGeometry& none = object[affctx::kPound];
  EXPECT_EQ(none.status, GeometryStatus::kNoPixels);
  EXPECT_NE(none.message.find("pound"), std::string::npos) << none.message;

  const AffordanceGeometry& d = object[affctx::kContain];
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.axis_status, GeometryStatus::kDegenerateAxis) << "a disc has no direction";
  EXPECT_GT(d.spread_ratio, 0.9);
  EXPECT_NE(d.axis_message.find("isotropic"), std::string::npos) << d.axis_message;
  EXPECT_EQ(grasp_target(object, affctx::kContain).status, GeometryStatus::kDegenerateAxis);
  EXPECT_TRUE(place_target(object, affctx::kContain).ok()) << "placing needs no direction";

  // The grasp bar without depth: too few points.
  Frame holed{f.label, f.depth.clone()};
  holed.depth.setTo(0, f.label == affctx::kGrasp);
  const ObjectGeometry no_depth = object_geometry({whole(f)}, holed.label, holed.depth, camera);
  const AffordanceGeometry& g = no_depth[affctx::kGrasp];
  EXPECT_EQ(g.status, GeometryStatus::kTooFewPoints);
  EXPECT_EQ(g.missing_depth, g.pixels);
  EXPECT_GT(g.pixels, 100);
  EXPECT_NE(g.message.find("usable depth"), std::string::npos) << g.message;
  const GraspTarget t = grasp_target(no_depth);
  EXPECT_EQ(t.status, GeometryStatus::kTooFewPoints);
  EXPECT_EQ(t.message, g.message);
  GeometryOptions few;
  few.min_points = g.pixels + 1;
  EXPECT_EQ(affordance_geometry({whole(f)}, affctx::kGrasp, f.label, f.depth, camera, object.table, few).status,
            GeometryStatus::kTooFewPoints)
      << "the minimum is configurable";

  // Depth only on the plates, no table: too few samples for any plane.
  const Frame floating = render(camera, {disc(Vector2d(0.5, 0), 0.03, 0.05, affctx::kContain)}, false);
  const ObjectGeometry no_table = object_geometry({whole(floating)}, floating.label, floating.depth, camera);
  EXPECT_FALSE(no_table.table.found);
  const AffordanceGeometry& c = no_table[affctx::kContain];
  ASSERT_TRUE(c.ok()) << c.message;
  EXPECT_EQ(c.height_status, GeometryStatus::kNoTablePlane);
  EXPECT_NE(c.height_message.find("table"), std::string::npos);
  const PlaceTarget place = place_target(no_table, affctx::kContain);
  EXPECT_TRUE(place.ok());
  EXPECT_FALSE(place.has_height);
}

// A hammer-like layout: a handle (grasp) along a direction, a head (pound) across its end; and a knife: a handle
// and a blade (cut) continuing it.
TEST(Targets, GraspPoseAndFunctionalPoints) {
  const Camera camera = top_down_camera();
  const double yaw = 2.3;  // the handle points back towards the base's -x: the TCP's x must still face +x
  const Vector2d dir(std::cos(yaw), std::sin(yaw));
  const Vector2d handle_centre(0.5, 0.0), head_centre = handle_centre + 0.13 * dir;
  const Frame f = render(camera, {bar(handle_centre, yaw, 0.2, 0.025, 0.02, affctx::kGrasp),
                                  bar(head_centre, yaw + M_PI / 2, 0.1, 0.04, 0.035, affctx::kPound)});
  const ObjectGeometry object = object_geometry({whole(f)}, f.label, f.depth, camera);
  const GraspTarget grasp = grasp_target(object);
  ASSERT_TRUE(grasp.ok()) << grasp.message;
  const Vector3d handle_dir(dir.x(), dir.y(), 0);
  EXPECT_LT((grasp.position - Vector3d(handle_centre.x(), handle_centre.y(), 0.02)).norm(), 0.001);
  EXPECT_GT(grasp.handle_axis.dot(handle_dir), 0.9998) << "towards the head, within 1 degree";
  EXPECT_NEAR(grasp.width, 0.025, 0.003);
  EXPECT_NEAR(grasp.length, 0.2, 0.003);
  const Eigen::Matrix3d r = grasp.base_from_tcp.linear();
  EXPECT_TRUE((r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_NEAR(r.determinant(), 1, 1e-12);
  EXPECT_TRUE(r.col(2).isApprox(Vector3d(0, 0, -1), 1e-12)) << "approach from above";
  EXPECT_LT(std::abs(r.col(1).dot(handle_dir)), std::sin(M_PI / 180)) << "fingers close across the handle";
  EXPECT_NEAR(r.col(1).z(), 0, 1e-12);
  EXPECT_GE(r.col(0).x(), 0) << "of the two yaws, the one facing the base's +x";
  EXPECT_TRUE(grasp.base_from_tcp.translation().isApprox(grasp.position));

  const FunctionalPoint pound = functional_point(object, affctx::kPound, &grasp);
  ASSERT_TRUE(pound.ok()) << pound.message;
  EXPECT_LT((pound.point - Vector3d(head_centre.x(), head_centre.y(), 0.035)).norm(), 0.001);
  EXPECT_TRUE(pound.has_grasp);
  EXPECT_NEAR(pound.along_tool_axis, 0.13, 0.002);
  EXPECT_NEAR(pound.offset_from_grasp.z(), 0.015, 0.001);
  EXPECT_FALSE(functional_point(object, affctx::kPound).has_grasp);
  EXPECT_EQ(functional_point(object, affctx::kScoop, &grasp).status, GeometryStatus::kNoPixels);

  // A knife: the blade continues the handle.
  const Vector2d blade_centre = handle_centre + 0.18 * dir;
  const Frame k = render(camera, {bar(handle_centre, yaw, 0.2, 0.02, 0.02, affctx::kGrasp),
                                  bar(blade_centre, yaw, 0.16, 0.03, 0.012, affctx::kCut)});
  const ObjectGeometry knife = object_geometry({whole(k)}, k.label, k.depth, camera);
  const GraspTarget knife_grasp = grasp_target(knife);
  ASSERT_TRUE(knife_grasp.ok());
  const CutEdge edge = cut_edge(knife, &knife_grasp);
  ASSERT_TRUE(edge.ok()) << edge.message;
  EXPECT_GT(edge.direction.dot(handle_dir), 0.9998) << "away from the hand, within 1 degree";
  EXPECT_NEAR(edge.length, 0.16, 0.003);
  EXPECT_LT((edge.midpoint - Vector3d(blade_centre.x(), blade_centre.y(), 0.012)).norm(), 0.0015);
  EXPECT_NEAR(edge.along_tool_axis, 0.18, 0.002);
  EXPECT_EQ(cut_edge(object).status, GeometryStatus::kNoPixels) << "the hammer has no blade";
}

TEST(Targets, PlacePointsAtTheTopPlusClearance) {
  const Camera camera = top_down_camera();
  // A cup seen from above: its rim (a ring 5 mm wide at 9 cm) around its floor (1 cm), both contain. The place
  // point lies over the rim's centre at the rim's height (the region's top), not at the region's mean height. And
  // a plate: support.
  Plate rim = disc(Vector2d(0.5, -0.05), 0.08, 0.09, affctx::kContain);
  rim.width = 0.07;
  const Plate floor = disc(Vector2d(0.5, -0.05), 0.07, 0.01, affctx::kContain);
  const Frame f = render(camera, {rim, floor, disc(Vector2d(0.5, 0.12), 0.1, 0.015, affctx::kSupport)});
  const ObjectGeometry object = object_geometry({whole(f)}, f.label, f.depth, camera);
  TargetOptions options;
  options.place_clearance_m = 0.03;
  const PlaceTarget cup = place_target(object, affctx::kContain, options);
  ASSERT_TRUE(cup.ok()) << cup.message;
  EXPECT_TRUE(cup.from_rim);
  EXPECT_NEAR(object[affctx::kContain].rim_radius, 0.0375, 0.003);
  EXPECT_LT((cup.position - Vector3d(0.5, -0.05, 0.12)).norm(), 0.0015);
  EXPECT_NEAR(cup.top_z, 0.09, 0.001);
  EXPECT_LT(object[affctx::kContain].centroid.z(), 0.05) << "most of what is seen is the floor";
  ASSERT_TRUE(cup.has_height);
  EXPECT_NEAR(cup.top_height, 0.09, 0.001);
  GeometryOptions symmetric;
  symmetric.points.keep_near_surfaces = false;
  const ObjectGeometry rim_dropped = object_geometry({whole(f)}, f.label, f.depth, camera, symmetric);
  EXPECT_NEAR(place_target(rim_dropped, affctx::kContain).top_z, 0.01, 0.001)
      << "a symmetric band around the floor's depth drops the rim";
  const PlaceTarget plate = place_target(object, affctx::kSupport);
  ASSERT_TRUE(plate.ok());
  EXPECT_FALSE(plate.from_rim);
  EXPECT_LT((plate.position - Vector3d(0.5, 0.12, 0.035)).norm(), 0.0015);
  EXPECT_EQ(place_target(object, affctx::kPound).status, GeometryStatus::kNoPixels);
  EXPECT_THROW(place_target(object, 0), std::invalid_argument);
}

// What an oblique camera sees of a deep container: the far half of the rim and inner wall (a half ring here) and
// part of the floor. The mean of the points, and of the top ones, lies towards the far side; the rim circle's centre
// is the opening's.
TEST(Targets, PlacePointOverTheOpeningWhenOnlyTheFarRimIsSeen) {
  const Camera camera = top_down_camera();
  const Vector2d centre(0.5, 0.02);
  Plate far_rim = disc(centre, 0.09, 0.1, affctx::kContain);
  far_rim.width = 0.07;
  far_rim.half = Vector2d(1, 0.3);
  const Frame f = render(camera, {far_rim, disc(centre + Vector2d(0.01, 0), 0.05, 0.01, affctx::kContain)});
  const ObjectGeometry object = object_geometry({whole(f)}, f.label, f.depth, camera);
  const AffordanceGeometry& g = object[affctx::kContain];
  ASSERT_TRUE(g.ok()) << g.message;
  ASSERT_TRUE(g.rim_found);
  EXPECT_NEAR(g.rim_radius, 0.04, 0.004);
  EXPECT_GT((g.top_centre.head<2>() - centre).norm(), 0.01) << "the far half's own centre";
  const PlaceTarget place = place_target(object, affctx::kContain);
  ASSERT_TRUE(place.ok());
  EXPECT_TRUE(place.from_rim);
  EXPECT_LT((place.position.head<2>() - centre).norm(), 0.003);
  EXPECT_NEAR(place.position.z(), 0.12, 0.001);
}

TEST(AffordanceGeometry, RejectsWrongInputs) {
  const Camera camera = top_down_camera();
  const Frame f = render(camera, {disc(Vector2d(0.5, 0), 0.05, 0.02, 1)});
  EXPECT_THROW(object_geometry({cv::Rect(700, 10, 20, 20)}, f.label, f.depth, camera), std::invalid_argument);
  EXPECT_THROW(object_geometry({whole(f)}, f.label, f.depth, camera.resized(320, 240)), std::invalid_argument);
  cv::Mat depth_f;
  f.depth.convertTo(depth_f, CV_32F);
  EXPECT_THROW(object_geometry({whole(f)}, f.label, depth_f, camera), std::invalid_argument);
  EXPECT_THROW(affordance_geometry({whole(f)}, 8, f.label, f.depth, camera, TablePlane{}), std::invalid_argument);
}

TEST(AffordanceGeometry, BoxToRectCoversThePixels) {
  EXPECT_EQ(box_to_rect({10.f, 20.f, 30.f, 25.f}), cv::Rect(10, 20, 20, 5));
  EXPECT_EQ(box_to_rect({10.4f, 20.6f, 29.2f, 24.9f}), cv::Rect(10, 20, 20, 5));
  EXPECT_EQ(box_to_rect({0.f, 0.f, 0.f, 0.f}).area(), 0);
}

}  // namespace
}  // namespace affctx::arm
