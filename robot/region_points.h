// A region of a depth image as 3D points: the pixels of a mask (or of one label inside a box) that have depth,
// back-projected, with the depth outliers dropped. Depth near a region's border mixes foreground and background
// (flying pixels) and Kinect holes leave pixels without depth, so every pixel is accounted for: kept, without depth,
// or an outlier.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "robot/camera.h"

namespace affctx::arm {

struct RegionPointsOptions {
  // A pixel whose depth lies more than max(mad_k * MAD, min_band_mm) beyond the region's median depth is an
  // outlier (MAD: the median absolute deviation of the region's depths). 3 MADs are 2 standard deviations of
  // Gaussian noise, and a whole region at one depth (MAD 0) still keeps Kinect noise within the band (its sigma is
  // 1-3 mm under a metre).
  double mad_k = 3;
  double min_band_mm = 6;
  // What lies behind a region (the background seen through flying pixels at its border, a label bled onto the wall)
  // is farther than the region: beyond the band on the far side a pixel is always an outlier. On the near side a
  // region may rise well above its bulk (a cup's rim over its floor seen from above, where the floor holds most
  // pixels and the MAD is a few mm): there a pixel is kept when at least 3 of its 8 neighbours in the region lie
  // within min_band_mm of its depth (a surface), and dropped when isolated (speckle). false: the plain symmetric
  // band.
  bool keep_near_surfaces = true;
};

// Kept pixels and their points, in the same order; counts of all region pixels. Guarantees
// region_pixels == pixels.size() + missing_depth + outliers.
struct RegionPoints {
  std::vector<cv::Point> pixels;           // (u, v) of the kept pixels
  std::vector<float> depth_mm;             // their depths
  std::vector<Eigen::Vector3d> camera;     // camera frame, metres
  std::vector<Eigen::Vector3d> base;       // base frame, metres
  int region_pixels = 0;                   // pixels in the region
  int missing_depth = 0;                   // of those, without depth (0 in the depth map)
  int outliers = 0;                        // of those with depth, dropped as outliers
  double median_depth_mm = 0, mad_mm = 0;  // of the pixels with depth (0 when there are none)
  size_t size() const { return pixels.size(); }
};

// The region is the non-zero pixels of `mask` (CV_8U, the depth map's size), inside `box` when given (clipped to
// the image). depth_mm: CV_16U, millimetres, 0 = missing; the camera must be at the depth map's size. Throws
// std::invalid_argument on another type or size.
RegionPoints region_points(const cv::Mat& mask, const cv::Mat& depth_mm, const Camera& camera,
                           const RegionPointsOptions& options = {}, const cv::Rect* box = nullptr);

// The region is the pixels of `label` (CV_8U) equal to `id` inside `box` (clipped to the image).
RegionPoints label_points(const cv::Mat& label, int id, const cv::Rect& box, const cv::Mat& depth_mm,
                          const Camera& camera, const RegionPointsOptions& options = {});

}  // namespace affctx::arm
