// robot/region_points: every pixel of a region is kept, counted as without depth, or dropped as a depth outlier;
// injected holes and outliers are found exactly, and the kept points are the pixels' back-projections.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "robot/region_points.h"

namespace affctx::arm {
namespace {

TEST(RegionPoints, CountsHolesAndOutliersExactly) {
  const Camera camera;
  cv::Mat depth(480, 640, CV_16U, cv::Scalar(900));
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8U);
  mask(cv::Rect(200, 150, 100, 40)).setTo(1);  // 4000 pixels
  int holes = 0, outliers = 0;
  for (int v = 150; v < 190; ++v)
    for (int u = 200; u < 300; ++u) {
      const int k = (u * 7 + v * 13) % 50;
      if (k == 0) {
        depth.at<uint16_t>(v, u) = 0;
        ++holes;
      } else if (k == 1) {
        depth.at<uint16_t>(v, u) = 400;  // a flying pixel in front
        ++outliers;
      } else if (k == 2) {
        depth.at<uint16_t>(v, u) = 2500;  // the wall behind
        ++outliers;
      } else if (k == 3) {
        depth.at<uint16_t>(v, u) = 904;  // within the minimum band (6 mm): kept
      }
    }
  ASSERT_GT(holes, 50);
  const RegionPoints points = region_points(mask, depth, camera);
  EXPECT_EQ(points.region_pixels, 4000);
  EXPECT_EQ(points.missing_depth, holes);
  EXPECT_EQ(points.outliers, outliers);
  EXPECT_EQ(static_cast<int>(points.size()), 4000 - holes - outliers);
  EXPECT_DOUBLE_EQ(points.median_depth_mm, 900);
  EXPECT_DOUBLE_EQ(points.mad_mm, 0);
  ASSERT_EQ(points.camera.size(), points.size());
  ASSERT_EQ(points.base.size(), points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const cv::Point p = points.pixels[i];
    EXPECT_TRUE(points.camera[i].isApprox(camera.back_project(p.x, p.y, depth.at<uint16_t>(p)), 1e-12));
    EXPECT_TRUE(points.base[i].isApprox(camera.base_from_camera * points.camera[i], 1e-12));
    EXPECT_GT(points.depth_mm[i], 899);
  }
}

// On a region whose depth spreads (a slanted surface), the band follows the spread: the whole slope is kept, a
// pixel far off it is not.
TEST(RegionPoints, BandWidensWithTheRegionsOwnSpread) {
  const Camera camera;
  cv::Mat depth(480, 640, CV_16U, cv::Scalar(0));
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8U);
  for (int v = 100; v < 300; ++v)
    for (int u = 300; u < 320; ++u) {
      mask.at<uint8_t>(v, u) = 255;
      depth.at<uint16_t>(v, u) = static_cast<uint16_t>(700 + (v - 100));  // 700..899 mm
    }
  depth.at<uint16_t>(200, 310) = 1200;
  const RegionPoints points = region_points(mask, depth, camera);
  EXPECT_EQ(points.outliers, 1);
  EXPECT_EQ(points.missing_depth, 0);
  EXPECT_NEAR(points.mad_mm, 50, 1.0);  // a uniform spread of 200 mm: MAD = a quarter of it
  RegionPointsOptions tight;
  tight.mad_k = 1;
  tight.keep_near_surfaces = false;
  EXPECT_GT(region_points(mask, depth, camera, tight).outliers, 1900) << "1 MAD keeps only the middle half";
  tight.keep_near_surfaces = true;
  const int far_only = region_points(mask, depth, camera, tight).outliers;
  EXPECT_GT(far_only, 900) << "the far quarter goes";
  EXPECT_LT(far_only, 1100) << "the near quarter is a surface and stays";
}

// A region mostly at one depth (MAD 0) with a raised strip (a cup's rim over its floor from above) and, beyond
// the band on both sides, isolated speckle: the strip is a surface and stays, the speckle goes; a far-side patch
// (the background) goes however coherent it is.
TEST(RegionPoints, NearSurfacesStayIsolatedSpeckleGoes) {
  const Camera camera;
  cv::Mat depth(480, 640, CV_16U, cv::Scalar(800));
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8U);
  mask(cv::Rect(100, 100, 100, 100)).setTo(1);    // 10000 pixels at 800 mm
  depth(cv::Rect(100, 100, 100, 4)).setTo(720);   // a raised strip 4 rows high: 400
  depth(cv::Rect(100, 190, 100, 3)).setTo(1500);  // a far patch: 300
  depth.at<uint16_t>(150, 150) = 700;             // near speckle
  depth.at<uint16_t>(160, 120) = 900;             // far speckle
  const RegionPoints points = region_points(mask, depth, camera);
  EXPECT_EQ(points.outliers, 300 + 2);
  EXPECT_EQ(static_cast<int>(points.size()), 10000 - 302);
  RegionPointsOptions symmetric;
  symmetric.keep_near_surfaces = false;
  EXPECT_EQ(region_points(mask, depth, camera, symmetric).outliers, 400 + 300 + 2);
}

TEST(RegionPoints, LabelInsideBoxOnly) {
  const Camera camera;
  cv::Mat depth(480, 640, CV_16U, cv::Scalar(800));
  cv::Mat label = cv::Mat::zeros(480, 640, CV_8U);
  label(cv::Rect(100, 100, 50, 50)).setTo(3);
  label(cv::Rect(400, 100, 50, 50)).setTo(3);  // another object's scoop, outside the box
  label(cv::Rect(120, 120, 10, 10)).setTo(1);
  const RegionPoints points = label_points(label, 3, cv::Rect(90, 90, 100, 100), depth, camera);
  EXPECT_EQ(points.region_pixels, 2500 - 100);
  EXPECT_EQ(static_cast<int>(points.size()), 2400);
  const RegionPoints clipped = label_points(label, 3, cv::Rect(-50, -50, 175, 175), depth, camera);
  EXPECT_EQ(clipped.region_pixels, 25 * 25 - 25) << "the box is clipped to the image; (120..124)^2 is grasp";
  const RegionPoints none = label_points(label, 5, cv::Rect(90, 90, 100, 100), depth, camera);
  EXPECT_EQ(none.region_pixels, 0);
  EXPECT_EQ(none.size(), 0u);
}

TEST(RegionPoints, RejectsWrongInputs) {
  const Camera camera;
  const cv::Mat depth(480, 640, CV_16U, cv::Scalar(800));
  const cv::Mat mask = cv::Mat::zeros(480, 640, CV_8U);
  EXPECT_THROW(region_points(cv::Mat::zeros(480, 640, CV_32S), depth, camera), std::invalid_argument);
  EXPECT_THROW(region_points(mask, cv::Mat(480, 640, CV_32F, cv::Scalar(800)), camera), std::invalid_argument);
  EXPECT_THROW(region_points(cv::Mat::zeros(240, 320, CV_8U), depth, camera), std::invalid_argument);
  EXPECT_THROW(region_points(mask, depth, camera.resized(320, 240)), std::invalid_argument)
      << "intrinsics for another size";
}

}  // namespace
}  // namespace affctx::arm
