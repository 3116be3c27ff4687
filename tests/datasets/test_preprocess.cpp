#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "datasets/preprocess.h"
#include "datasets/umd_sample.h"

namespace affctx::datasets {
namespace {

TEST(Preprocess, MinMaxDepthOverValidPixelsAndMissingIsZero) {
  // 1x4: missing, 500, 1000, 750 mm.
  cv::Mat depth = (cv::Mat_<uint16_t>(1, 4) << 0, 500, 1000, 750);
  const cv::Mat out = normalize_depth(depth, {});
  EXPECT_FLOAT_EQ(out.at<float>(0, 0), 0.f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 1), 0.f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 2), 255.f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 3), 127.5f);
}

TEST(Preprocess, FixedDepthRangeClampsAndNanIsZero) {
  PreprocessOptions options;
  options.depth_mode = DepthMode::kFixed;
  options.fixed_min_mm = 400;
  options.fixed_max_mm = 1400;
  cv::Mat depth = (cv::Mat_<float>(1, 5) << std::numeric_limits<float>::quiet_NaN(), 300, 400, 900, 2000);
  const cv::Mat out = normalize_depth(depth, options);
  EXPECT_FLOAT_EQ(out.at<float>(0, 0), 0.f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 1), 0.f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 2), 0.f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 3), 127.5f);
  EXPECT_FLOAT_EQ(out.at<float>(0, 4), 255.f);
  options.fixed_max_mm = 400;
  EXPECT_THROW(normalize_depth(depth, options), std::invalid_argument);
}

// Depth maps of UMD-like scenes, ray-cast analytically with the Kinect intrinsics at 640x480. World: millimetres,
// z up, the table top at z = 0.
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDegree = 3.14159265358979323846 / 180.0;

enum Surface : uint8_t { kNothing, kBoxTop, kBoxSide, kTable, kWall, kFloor, kObjectTop, kObjectSide };

struct Camera {
  cv::Vec3d position, right, down, forward;  // the camera's X, Y, Z axes in the world
};

// The camera at `position` looking at `target`, rolled by `roll_deg` about its optical axis.
Camera look_at(const cv::Vec3d& position, const cv::Vec3d& target, double roll_deg = 0) {
  Camera camera;
  camera.position = position;
  camera.forward = cv::normalize(target - position);
  const cv::Vec3d right = cv::normalize(camera.forward.cross(cv::Vec3d(0, 0, 1)));
  const cv::Vec3d down = camera.forward.cross(right);
  const double c = std::cos(roll_deg * kDegree), s = std::sin(roll_deg * kDegree);
  camera.right = c * right + s * down;
  camera.down = -s * right + c * down;
  return camera;
}

// The camera `distance` mm from `target`, `elevation_deg` above the horizontal, on the -y side of it.
Camera orbit(const cv::Vec3d& target, double distance, double elevation_deg, double roll_deg = 0) {
  const double e = elevation_deg * kDegree;
  return look_at(target + distance * cv::Vec3d(0, -std::cos(e), std::sin(e)), target, roll_deg);
}

// A world plane (unit normal n, n . X = c) in the camera's frame as fit_support_plane reports it.
SupportPlane plane_in_camera(const Camera& camera, const cv::Vec3d& n, double c) {
  SupportPlane plane;
  plane.normal = {camera.right.dot(n), camera.down.dot(n), camera.forward.dot(n)};
  plane.offset_mm = n.dot(camera.position) - c;  // the camera's height above it
  if (plane.offset_mm < 0) {
    plane.normal = -plane.normal;
    plane.offset_mm = -plane.offset_mm;
  }
  return plane;
}

struct Scene {
  bool box = true;             // a turntable box centred over the world origin
  double box_half = 175;       // 0.35 x 0.35 m top
  double box_height = 150;     // its top above the table
  double table_radius = 600;   // a disc at z = 0
  double wall_y = 900;         // vertical, behind the box centre
  double floor_z = -750;
  bool object = true;
  cv::Vec3d object_lo{-80, -30, 150}, object_hi{80, 40, 175};  // a 25 mm slab on the box top
  // A flat rectangle (a blade) centred at blade_centre, 2 half_x wide along x and 2 half_y deep, its far edge raised
  // by tilt_deg about the x axis.
  bool blade = false;
  cv::Vec3d blade_centre{0, 0, 0};
  double blade_half_x = 0, blade_half_y = 0, blade_tilt_deg = 0;
};

struct Frame {
  cv::Mat depth;    // CV_16U millimetres, 0 missing
  cv::Mat surface;  // CV_8U Surface
};

// Entry distance of a ray into the axis-aligned box [lo, hi], or kInf.
double hit_box(const cv::Vec3d& origin, const cv::Vec3d& direction, const cv::Vec3d& lo, const cv::Vec3d& hi) {
  double near = 0, far = kInf;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(direction[a]) < 1e-12) {
      if (origin[a] < lo[a] || origin[a] > hi[a]) return kInf;
      continue;
    }
    double t1 = (lo[a] - origin[a]) / direction[a], t2 = (hi[a] - origin[a]) / direction[a];
    if (t1 > t2) std::swap(t1, t2);
    near = std::max(near, t1);
    far = std::min(far, t2);
    if (near > far) return kInf;
  }
  return near > 0 ? near : kInf;
}

double hit_plane(const cv::Vec3d& origin, const cv::Vec3d& direction, const cv::Vec3d& n, double c) {
  const double along = n.dot(direction);
  if (std::abs(along) < 1e-12) return kInf;
  const double t = (c - n.dot(origin)) / along;
  return t > 0 ? t : kInf;
}

// Each pixel's ray is (u - cx) / fx right, (v - cy) / fy down and 1 forward, so the distance along it is the
// camera z that a Kinect writes. Noise grows with depth (1.6 mm at 0.8 m, capped at 3), then whole millimetres;
// the 8 leftmost columns are missing as in registered Kinect depth.
Frame render_scene(const Scene& scene, const Camera& camera, uint64_t seed = 7, const CameraIntrinsics& k = {}) {
  Frame frame{cv::Mat(480, 640, CV_16U, cv::Scalar(0)), cv::Mat(480, 640, CV_8U, cv::Scalar(kNothing))};
  cv::RNG rng(seed);
  const cv::Vec3d up(0, 0, 1), wall_normal(0, 1, 0);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const cv::Vec3d& o = camera.position;
      const cv::Vec3d d = (u - k.cx) / k.fx * camera.right + (v - k.cy) / k.fy * camera.down + camera.forward;
      double best = kInf;
      Surface what = kNothing;
      const auto consider = [&](double t, Surface s) {
        if (t < best) {
          best = t;
          what = s;
        }
      };
      if (scene.box) {
        const double t = hit_box(o, d, {-scene.box_half, -scene.box_half, 0},
                                 {scene.box_half, scene.box_half, scene.box_height});
        consider(t, std::abs((o + t * d)[2] - scene.box_height) < 1e-6 ? kBoxTop : kBoxSide);
      }
      if (scene.object) {
        const double t = hit_box(o, d, scene.object_lo, scene.object_hi);
        consider(t, std::abs((o + t * d)[2] - scene.object_hi[2]) < 1e-6 ? kObjectTop : kObjectSide);
      }
      if (scene.blade) {
        const double tilt = scene.blade_tilt_deg * kDegree;
        const cv::Vec3d across(1, 0, 0), along(0, std::cos(tilt), std::sin(tilt)), normal = across.cross(along);
        const double t = hit_plane(o, d, normal, normal.dot(scene.blade_centre));
        const cv::Vec3d local = o + t * d - scene.blade_centre;
        if (std::abs(local.dot(across)) <= scene.blade_half_x && std::abs(local.dot(along)) <= scene.blade_half_y)
          consider(t, kObjectTop);
      }
      const double t_table = hit_plane(o, d, up, 0);
      const cv::Vec3d on_table = o + t_table * d;
      if (std::hypot(on_table[0], on_table[1]) <= scene.table_radius) consider(t_table, kTable);
      consider(hit_plane(o, d, wall_normal, scene.wall_y), kWall);
      consider(hit_plane(o, d, up, scene.floor_z), kFloor);
      if (what == kNothing || u < 8) continue;
      const double sigma = std::min(3.0, 1.0 + 1e-6 * best * best);
      frame.depth.at<uint16_t>(v, u) = cv::saturate_cast<uint16_t>(best + rng.gaussian(sigma));
      frame.surface.at<uint8_t>(v, u) = what;
    }
  }
  return frame;
}

cv::Mat as_float(const cv::Mat& depth) {
  cv::Mat mm;
  depth.convertTo(mm, CV_32F);
  return mm;
}

double angle_deg(const cv::Vec3d& a, const cv::Vec3d& b) {
  return std::acos(std::clamp(a.dot(b) / (cv::norm(a) * cv::norm(b)), -1.0, 1.0)) / kDegree;
}

// Mean of `values` (CV_32F) over the pixels of `surface` that are valid.
double mean_over(const cv::Mat& values, const Frame& frame, Surface surface) {
  return cv::mean(values, (frame.surface == surface) & (frame.depth > 0))[0];
}

double max_over(const cv::Mat& values, const cv::Mat& mask) {
  double lo = 0, hi = 0;
  cv::minMaxLoc(values, &lo, &hi, nullptr, nullptr, mask);
  return hi;
}

// The box of the pixels of `surface`, as a roi.
cv::Rect bounding_rect_of(const Frame& frame, Surface surface) {
  cv::Mat mask = frame.surface == surface;
  return cv::boundingRect(mask);
}

// The camera 0.8 m from the box top's centre at 45 degrees: the box top, the table around it and the wall behind
// each take a large share of the frame, the 160 x 70 x 25 mm slab a few percent at the centre.
TEST(SupportPlane, OnAUmdLikeFrameTheBoxTopIsChosen) {
  const Scene scene;
  const Camera camera = orbit({0, 0, scene.box_height}, 800, 45);
  const Frame frame = render_scene(scene, camera);
  for (const Surface s : {kBoxTop, kTable, kWall, kObjectTop})
    ASSERT_GT(cv::countNonZero(frame.surface == s), 640 * 480 / 100) << "surface " << int(s) << " is in view";
  const CameraIntrinsics k;
  const SupportPlane plane = fit_support_plane(as_float(frame.depth), k);
  ASSERT_TRUE(plane.found());
  EXPECT_GE(plane.candidates, 3);  // box top, table, wall at least
  const SupportPlane truth = plane_in_camera(camera, {0, 0, 1}, scene.box_height);
  EXPECT_LT(angle_deg(plane.normal, truth.normal), 1.0);
  EXPECT_NEAR(plane.offset_mm, truth.offset_mm, 2.0);
  EXPECT_NEAR(cv::norm(plane.normal), 1.0, 1e-9);

  PreprocessOptions options;
  options.depth_mode = DepthMode::kTable;
  bool found = false;
  const cv::Mat out = normalize_depth(frame.depth, options, &found);
  EXPECT_TRUE(found);
  // The slab's top is 25 mm above the box top: 25 / 160 * 255 = 39.8; the noise is 1.6 mm (2.6 units).
  const double slab = 25.0 / 160.0 * 255.0;
  EXPECT_NEAR(mean_over(out, frame, kObjectTop), slab, 2.0);
  const cv::Mat slab_top = (frame.surface == kObjectTop) & (frame.depth > 0);
  const cv::Mat near_slab = slab_top & (cv::abs(out - slab) < 10.0);
  EXPECT_GT(cv::countNonZero(near_slab), 0.98 * cv::countNonZero(slab_top));
  // The box top is 0 up to its noise (clamped below); the table and the floor, below it, are 0.
  EXPECT_LT(mean_over(out, frame, kBoxTop), 2.0);
  EXPECT_EQ(max_over(out, frame.surface == kTable), 0.0);
  EXPECT_EQ(max_over(out, frame.surface == kFloor), 0.0);
  // The wall maps to its height above the box top's level: 0 low down, ~20 mm at the top of this view.
  EXPECT_LT(cv::mean(out(cv::Rect(100, 0, 440, 3)))[0], 255.0 * 40 / 160);
  EXPECT_EQ(cv::countNonZero(out(cv::Rect(0, 0, 8, 480))), 0) << "missing depth is 0";
  // normalize_depth maps height_above: a pixel of the slab.
  const cv::Point p = bounding_rect_of(frame, kObjectTop).tl() + cv::Point(10, 5);
  ASSERT_EQ(frame.surface.at<uint8_t>(p), kObjectTop);
  EXPECT_FLOAT_EQ(out.at<float>(p), static_cast<float>(height_above(plane, k, p.x, p.y, frame.depth.at<uint16_t>(p)) *
                                                       255.0 / 160.0));
}

// The old generator's view: a tilted table alone fills the frame (no box, no wall in view), a 40 mm slab on it.
TEST(SupportPlane, ATableFillingTheViewIsTheSupport) {
  Scene scene;
  scene.box = false;
  scene.table_radius = 5000;
  scene.object_lo = {-60, -40, 0};
  scene.object_hi = {60, 40, 40};
  const Camera camera = look_at({150, -500, 650}, {0, 0, 0}, 8.0);
  const Frame frame = render_scene(scene, camera, 11);
  ASSERT_GT(cv::countNonZero(frame.surface == kTable), 640 * 480 * 8 / 10);
  const SupportPlane plane = fit_support_plane(as_float(frame.depth), {});
  ASSERT_TRUE(plane.found());
  const SupportPlane truth = plane_in_camera(camera, {0, 0, 1}, 0);
  EXPECT_LT(angle_deg(plane.normal, truth.normal), 1.0);
  EXPECT_NEAR(plane.offset_mm, truth.offset_mm, 2.0);
  PreprocessOptions options;
  options.depth_mode = DepthMode::kTable;
  const cv::Mat out = normalize_depth(frame.depth, options);
  EXPECT_NEAR(mean_over(out, frame, kObjectTop), 40.0 / 160.0 * 255.0, 2.0);
  EXPECT_LT(mean_over(out, frame, kTable), 2.0);
  // Taller than the range clamps to 255.
  options.table_max_height_mm = 30.f;
  EXPECT_EQ(cv::countNonZero((normalize_depth(frame.depth, options) == 255.f) & (frame.surface == kObjectTop)),
            cv::countNonZero((frame.surface == kObjectTop) & (frame.depth > 0)));
}

// An object on the table beside the box, off the image centre: with its box as the roi the plane under it (the
// table) is chosen; without, the box top under the image centre still is.
TEST(SupportPlane, ARegionOfInterestPicksThePlaneUnderIt) {
  Scene scene;
  scene.object_lo = {-300, -280, 0};
  scene.object_hi = {-220, -200, 30};
  const Camera camera = orbit({0, 0, scene.box_height}, 800, 45);
  const Frame frame = render_scene(scene, camera, 5);
  const cv::Mat depth = as_float(frame.depth);
  const CameraIntrinsics k;
  const cv::Rect roi = bounding_rect_of(frame, kObjectTop) | bounding_rect_of(frame, kObjectSide);
  ASSERT_GT(roi.area(), 100);
  ASSERT_LT(roi.x + roi.width, 220) << "the object is off-centre";

  const SupportPlane table = fit_support_plane(depth, k, &roi);
  ASSERT_TRUE(table.found());
  const SupportPlane table_truth = plane_in_camera(camera, {0, 0, 1}, 0);
  EXPECT_LT(angle_deg(table.normal, table_truth.normal), 1.0);
  EXPECT_NEAR(table.offset_mm, table_truth.offset_mm, 2.0);
  double height_sum = 0;
  int count = 0;
  for (int v = roi.y; v < roi.y + roi.height; ++v)
    for (int u = roi.x; u < roi.x + roi.width; ++u)
      if (frame.surface.at<uint8_t>(v, u) == kObjectTop && frame.depth.at<uint16_t>(v, u) > 0) {
        height_sum += height_above(table, k, u, v, frame.depth.at<uint16_t>(v, u));
        ++count;
      }
  ASSERT_GT(count, 0);
  EXPECT_NEAR(height_sum / count, 30.0, 1.0);

  const SupportPlane box_top = fit_support_plane(depth, k);
  ASSERT_TRUE(box_top.found());
  EXPECT_NEAR(box_top.offset_mm, plane_in_camera(camera, {0, 0, 1}, scene.box_height).offset_mm, 2.0);
  const cv::Rect empty(10, 10, 0, 5);
  EXPECT_THROW(fit_support_plane(depth, k, &empty), std::invalid_argument);
}

// A flat part big enough to be a plane of its own (a 320 x 120 mm blade at the image centre, 2 degrees off the
// table, 6.5 mm above it at its near edge: out of the table's 6 mm band) is a layer on the table, and the table
// stays the support. Taken for the support, the blade's plane would tilt the whole table by 2 degrees.
TEST(SupportPlane, AFlatPartLyingOnTheTableIsNotTheSupport) {
  Scene scene;
  scene.box = false;
  scene.object = false;
  scene.table_radius = 5000;
  scene.blade = true;
  scene.blade_half_x = 160;
  scene.blade_half_y = 60;
  scene.blade_tilt_deg = 2;
  const double centre_height = 6.5 + 60 * std::sin(2 * kDegree);  // 8.6 mm
  scene.blade_centre = {0, 0, centre_height};
  const Camera camera = orbit({0, 0, 0}, 600, 50);
  const Frame frame = render_scene(scene, camera, 13);
  ASSERT_GT(cv::countNonZero(frame.surface == kObjectTop), 640 * 480 * 6 / 100);
  const SupportPlane plane = fit_support_plane(as_float(frame.depth), {});
  ASSERT_TRUE(plane.found());
  EXPECT_GE(plane.candidates, 2) << "the blade is a plane of its own";
  const SupportPlane truth = plane_in_camera(camera, {0, 0, 1}, 0);
  EXPECT_LT(angle_deg(plane.normal, truth.normal), 1.0);
  EXPECT_NEAR(plane.offset_mm, truth.offset_mm, 2.0);
  PreprocessOptions options;
  options.depth_mode = DepthMode::kTable;
  const cv::Mat out = normalize_depth(frame.depth, options);
  EXPECT_NEAR(mean_over(out, frame, kObjectTop), centre_height * 255 / 160, 2.0);
  EXPECT_LT(mean_over(out, frame, kTable), 2.0);
}

TEST(SupportPlane, TheSameFrameGivesTheSamePlaneBitForBit) {
  const Scene scene;
  const Frame frame = render_scene(scene, orbit({0, 0, scene.box_height}, 800, 45), 3);
  const cv::Mat depth = as_float(frame.depth);
  const SupportPlane a = fit_support_plane(depth, {}), b = fit_support_plane(depth.clone(), {});
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a.normal[i], b.normal[i]);
  EXPECT_EQ(a.offset_mm, b.offset_mm);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.candidates, b.candidates);
  PreprocessOptions options;
  options.depth_mode = DepthMode::kTable;
  EXPECT_EQ(cv::norm(normalize_depth(frame.depth, options), normalize_depth(frame.depth.clone(), options),
                     cv::NORM_INF),
            0.0);
}

TEST(SupportPlane, NoPlaneWithoutEnoughDepthOrOnlyEdgeOn) {
  const CameraIntrinsics k;
  EXPECT_FALSE(fit_support_plane(cv::Mat(480, 640, CV_32F, cv::Scalar(0)), k).found());
  // 25 valid samples (every 4th row and column of 20 x 20 pixels): too few.
  cv::Mat sparse(480, 640, CV_32F, cv::Scalar(0));
  sparse(cv::Rect(300, 200, 20, 20)).setTo(900);
  EXPECT_FALSE(fit_support_plane(sparse, k).found());
  // One row of pixels at one depth is a line in space; at noisy depths it is a plane through the camera (seen
  // edge-on): neither is a support.
  cv::Mat line(480, 640, CV_32F, cv::Scalar(0));
  line.row(240).setTo(900);
  EXPECT_FALSE(fit_support_plane(line, k).found());
  cv::RNG rng(1);
  for (int u = 0; u < 640; ++u) line.at<float>(240, u) = 900.f + static_cast<float>(rng.uniform(-40.0, 40.0));
  EXPECT_FALSE(fit_support_plane(line, k).found());
  const SupportPlane none = fit_support_plane(line, k);
  EXPECT_EQ(none.inliers, 0);

  PreprocessOptions options;
  options.depth_mode = DepthMode::kTable;
  bool found = true;
  EXPECT_EQ(cv::countNonZero(normalize_depth(cv::Mat(480, 640, CV_16U, cv::Scalar(0)), options, &found)), 0);
  EXPECT_FALSE(found);  // the dataset warns, naming the file
  found = true;
  EXPECT_EQ(cv::countNonZero(normalize_depth(sparse, options, &found)), 0);
  EXPECT_FALSE(found);
  found = false;
  normalize_depth(sparse, PreprocessOptions{}, &found);
  EXPECT_TRUE(found);  // min-max has no plane to miss

  EXPECT_THROW(fit_support_plane(cv::Mat(4, 4, CV_16U, cv::Scalar(800)), k), std::invalid_argument);
  CameraIntrinsics no_focal;
  no_focal.fx = 0;
  EXPECT_THROW(fit_support_plane(sparse, no_focal), std::invalid_argument);
  options.table_max_height_mm = 0.f;
  EXPECT_THROW(normalize_depth(sparse, options), std::invalid_argument);
  EXPECT_EQ(parse_depth_mode("table"), DepthMode::kTable);
  EXPECT_EQ(depth_mode_name(DepthMode::kTable), "table");
  EXPECT_THROW(parse_depth_mode("height"), std::invalid_argument);
}

// height_above is the signed distance of the back-projected pixel: here from the plane z = 1000 mm facing the
// camera, where pixel (u, v) at depth z lies z - 1000 mm behind it, whatever its column (pixel centres, no +0.5).
TEST(SupportPlane, HeightAboveIsTheSignedDistanceOnTheCamerasSide) {
  SupportPlane plane;
  plane.normal = {0, 0, -1};
  plane.offset_mm = 1000;
  const CameraIntrinsics k;
  EXPECT_DOUBLE_EQ(height_above(plane, k, 0, 0, 900), 100.0);
  EXPECT_DOUBLE_EQ(height_above(plane, k, 639, 479, 1100), -100.0);
  // The plane X = 0 (seen edge-on): column 319 is half a pixel left of cx = 319.5, at 525 mm half a millimetre.
  plane.normal = {1, 0, 0};
  plane.offset_mm = 0;
  EXPECT_DOUBLE_EQ(height_above(plane, k, 319, 100, 525), -0.5);
  EXPECT_DOUBLE_EQ(height_above(plane, CameraIntrinsics{525, 525, 319, 239}, 319, 100, 800), 0.0);
}

TEST(Preprocess, BlueIsReplacedByDepthAndMeansAreSubtracted) {
  cv::Mat bgr(1, 2, CV_8UC3);
  bgr.at<cv::Vec3b>(0, 0) = {10, 20, 30};
  bgr.at<cv::Vec3b>(0, 1) = {200, 100, 250};
  cv::Mat depth = (cv::Mat_<uint16_t>(1, 2) << 600, 800);
  const cv::Mat input = make_rgbd_input(bgr, depth, {});
  const cv::Vec3f a = input.at<cv::Vec3f>(0, 0), b = input.at<cv::Vec3f>(0, 1);
  EXPECT_FLOAT_EQ(a[0], 0.f - 144.f);  // nearest -> 0, blue (10) discarded
  EXPECT_FLOAT_EQ(a[1], 20.f - 115.95f);
  EXPECT_FLOAT_EQ(a[2], 30.f - 122.77f);
  EXPECT_FLOAT_EQ(b[0], 255.f - 144.f);
  EXPECT_FLOAT_EQ(b[1], 100.f - 115.95f);
  EXPECT_FLOAT_EQ(b[2], 250.f - 122.77f);
  const Tensor t = image_to_tensor(input);
  ASSERT_EQ(t.shape(), (Shape{3, 1, 2}));
  EXPECT_FLOAT_EQ(t[0 * 2 + 1], b[0]);
  EXPECT_FLOAT_EQ(t[1 * 2 + 0], a[1]);
  EXPECT_FLOAT_EQ(t[2 * 2 + 1], b[2]);
  EXPECT_EQ(cv::norm(tensor_to_image(t), input, cv::NORM_INF), 0.0);
}

TEST(Preprocess, ResizeToShorterSideWithLongerSideCapped) {
  PreprocessOptions options;  // 600 / 1000
  EXPECT_FLOAT_EQ(resize_scale(640, 480, options), 1.25f);
  EXPECT_EQ(scaled_size(640, 480, 1.25f), cv::Size(800, 600));
  options.max_side = 700;  // 800 would exceed it
  const float capped = resize_scale(640, 480, options);
  EXPECT_FLOAT_EQ(capped, 700.f / 640.f);
  EXPECT_EQ(scaled_size(640, 480, capped), cv::Size(700, 525));
  options.shorter_side = 120;
  options.max_side = 1000;
  EXPECT_EQ(scaled_size(640, 480, resize_scale(640, 480, options)), cv::Size(160, 120));
}

TEST(Preprocess, LabelsResizeByNearestNeighbour) {
  cv::Mat label = (cv::Mat_<uint8_t>(2, 2) << 1, 2, 3, 7);
  const cv::Mat up = resize_labels(label, {4, 4});
  const cv::Mat expected = (cv::Mat_<uint8_t>(4, 4) << 1, 1, 2, 2, 1, 1, 2, 2, 3, 3, 7, 7, 3, 3, 7, 7);
  EXPECT_EQ(cv::countNonZero(up != expected), 0);
  cv::Mat big(8, 8, CV_8U, cv::Scalar(0));
  big(cv::Rect(4, 0, 4, 8)).setTo(5);
  const cv::Mat down = resize_labels(big, {2, 2});
  // Only values that were in the map: no blending.
  EXPECT_EQ(down.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(down.at<uint8_t>(1, 1), 5);
}

TEST(Preprocess, TightBoxScaleAndFlip) {
  cv::Mat label(10, 20, CV_8U, cv::Scalar(0));
  label(cv::Rect(3, 2, 5, 4)).setTo(4);  // columns 3..7, rows 2..5
  label.at<uint8_t>(7, 9) = 1;
  const Box box = tight_box(label);
  EXPECT_EQ(box, (Box{3, 2, 10, 8}));
  EXPECT_EQ(scale_box(box, 0.5f), (Box{1.5f, 1, 5, 4}));
  EXPECT_EQ(flip_box(box, 20), (Box{10, 2, 17, 8}));
  EXPECT_EQ(flip_box(flip_box(box, 20), 20), box);
  EXPECT_EQ(tight_box(cv::Mat(3, 3, CV_8U, cv::Scalar(0))), (Box{0, 0, 0, 0}));
  const std::array<float, 7> present = {1, 0, 0, 1, 0, 0, 0};
  EXPECT_EQ(attributes_present(label), present);
}

TEST(Preprocess, FlipMirrorsImageMapsAndBoxTogether) {
  UmdSample sample;
  const int h = 3, w = 4;
  sample.image = Tensor(Shape{3, h, w});
  for (int64_t i = 0; i < sample.image.numel(); ++i) sample.image[i] = static_cast<float>(i);
  sample.label = cv::Mat(h, w, CV_8U, cv::Scalar(0));
  sample.label(cv::Rect(0, 1, 2, 1)).setTo(2);  // columns 0..1 of row 1
  for (int k = 0; k < 7; ++k) sample.ranks.push_back(sample.label == 2);
  sample.box = tight_box(sample.label);
  const UmdSample flipped = flip_sample(sample);
  EXPECT_TRUE(flipped.flipped);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        EXPECT_EQ(flipped.image[(c * h + y) * w + x], sample.image[(c * h + y) * w + (w - 1 - x)]);
  EXPECT_EQ(flipped.label.at<uint8_t>(1, 3), 2);
  EXPECT_EQ(flipped.label.at<uint8_t>(1, 0), 0);
  EXPECT_EQ(sample.label.at<uint8_t>(1, 0), 2) << "the original must not change";
  EXPECT_EQ(flipped.ranks[6].at<uint8_t>(1, 2), 255);
  // The flipped box is the tight box of the flipped label.
  EXPECT_EQ(flipped.box, tight_box(flipped.label));
  EXPECT_EQ(flip_sample(flipped).box, sample.box);
}

TEST(Preprocess, ZoomScalesImageMapsAndBoxAboutTheBoxCentre) {
  // A 40x30 sample whose object (label 4, box [10, 8, 30, 20)) is a bright rectangle on a zero background.
  UmdSample sample;
  const int h = 30, w = 40;
  sample.image = Tensor(Shape{3, h, w});
  sample.label = cv::Mat(h, w, CV_8U, cv::Scalar(0));
  sample.label(cv::Rect(10, 8, 20, 12)).setTo(4);
  sample.label(cv::Rect(10, 8, 2, 12)).setTo(1);  // a thin grasp part at the left edge of the object
  for (int k = 0; k < 7; ++k) sample.ranks.push_back(sample.label == k + 1);
  for (int c = 0; c < 3; ++c)
    for (int y = 8; y < 20; ++y)
      for (int x = 10; x < 30; ++x) sample.image[(c * h + y) * w + x] = 50.f;
  sample.box = tight_box(sample.label);
  sample.attributes = attributes_present(sample.label);
  sample.scale = 0.5f;

  const UmdSample out = zoom_sample(sample, 0.5f);  // about the centre (20, 14)
  EXPECT_EQ(out.box, (Box{15, 11, 25, 17}));
  EXPECT_EQ(out.box, tight_box(out.label)) << "the mapped box is the tight box of the zoomed label";
  EXPECT_FLOAT_EQ(out.scale, 0.25f);
  EXPECT_EQ(out.label.at<uint8_t>(14, 20), 4);
  EXPECT_EQ(out.label.at<uint8_t>(14, 15), 1);
  EXPECT_EQ(out.label.at<uint8_t>(5, 5), 0);
  EXPECT_EQ(out.ranks[3].at<uint8_t>(14, 20), 255);
  EXPECT_NEAR(out.image[(1 * h + 14) * w + 20], 50.f, 1e-3);
  EXPECT_FLOAT_EQ(out.image[(1 * h + 5) * w + 5], 0.f) << "outside the object stays background";
  EXPECT_EQ(sample.label.at<uint8_t>(8, 10), 1) << "the original must not change";

  // Zooming in 3x crops: the box is clipped to the image and the grasp part, pushed out, leaves the attributes.
  const UmdSample in = zoom_sample(sample, 3.f);
  EXPECT_EQ(in.box, (Box{0, 0, 40, 30}));
  EXPECT_EQ(in.attributes[0], 0.f);
  EXPECT_EQ(in.attributes[3], 1.f);
  EXPECT_NEAR(in.image[(2 * h + 15) * w + 20], 50.f, 1e-3);

  EXPECT_EQ(zoom_sample(sample, 1.f).box, sample.box);
  EXPECT_THROW(zoom_sample(sample, 0.f), std::invalid_argument);
}

}  // namespace
}  // namespace affctx::datasets
