#include "robot/region_points.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/statistics.h"

namespace affctx::arm {

namespace {

void check_inputs(const cv::Mat& map, const char* name, const cv::Mat& depth_mm, const Camera& camera) {
  if (map.type() != CV_8U) throw std::invalid_argument(std::string("region points: the ") + name + " must be CV_8U");
  if (depth_mm.type() != CV_16U) throw std::invalid_argument("region points: the depth map must be CV_16U (mm)");
  if (map.size() != depth_mm.size())
    throw std::invalid_argument(std::string("region points: the ") + name + " and the depth map differ in size");
  if (depth_mm.cols != camera.intrinsics.width || depth_mm.rows != camera.intrinsics.height)
    throw std::invalid_argument("region points: the depth map is " + std::to_string(depth_mm.cols) + "x" +
                                std::to_string(depth_mm.rows) + " but the camera's intrinsics are for " +
                                std::to_string(camera.intrinsics.width) + "x" + std::to_string(camera.intrinsics.height) +
                                " (Camera::resized)");
}

template <typename InRegion>
RegionPoints collect(const cv::Rect& window, const cv::Mat& depth_mm, const Camera& camera,
                     const RegionPointsOptions& options, InRegion in_region) {
  RegionPoints out;
  std::vector<cv::Point> candidates;
  std::vector<float> depths;
  for (int v = window.y; v < window.y + window.height; ++v) {
    const uint16_t* d = depth_mm.ptr<uint16_t>(v);
    for (int u = window.x; u < window.x + window.width; ++u) {
      if (!in_region(u, v)) continue;
      ++out.region_pixels;
      if (d[u] == 0) {
        ++out.missing_depth;
        continue;
      }
      candidates.emplace_back(u, v);
      depths.push_back(d[u]);
    }
  }
  if (depths.empty()) return out;
  out.median_depth_mm = median(std::vector<double>(depths.begin(), depths.end()));
  std::vector<float> deviations(depths.size());
  for (size_t i = 0; i < depths.size(); ++i)
    deviations[i] = std::abs(depths[i] - static_cast<float>(out.median_depth_mm));
  out.mad_mm = median(std::vector<double>(deviations.begin(), deviations.end()));
  const double band = std::max(options.mad_k * out.mad_mm, options.min_band_mm);
  const auto near_surface = [&](const cv::Point p, float depth) {
    int alike = 0;
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const int u = p.x + du, v = p.y + dv;
        if ((du == 0 && dv == 0) || !window.contains(cv::Point(u, v)) || !in_region(u, v)) continue;
        const uint16_t d = depth_mm.at<uint16_t>(v, u);
        alike += d > 0 && std::abs(d - depth) <= options.min_band_mm;
      }
    return alike >= 3;
  };
  for (size_t i = 0; i < depths.size(); ++i) {
    const bool nearer = depths[i] < out.median_depth_mm;
    if (deviations[i] > band && !(nearer && options.keep_near_surfaces && near_surface(candidates[i], depths[i]))) {
      ++out.outliers;
      continue;
    }
    const cv::Point p = candidates[i];
    out.pixels.push_back(p);
    out.depth_mm.push_back(depths[i]);
    out.camera.push_back(camera.back_project(p.x, p.y, depths[i]));
    out.base.push_back(camera.base_from_camera * out.camera.back());
  }
  return out;
}

}  // namespace

RegionPoints region_points(const cv::Mat& mask, const cv::Mat& depth_mm, const Camera& camera,
                           const RegionPointsOptions& options, const cv::Rect* box) {
  check_inputs(mask, "mask", depth_mm, camera);
  const cv::Rect whole(0, 0, mask.cols, mask.rows);
  const cv::Rect window = box ? (*box & whole) : whole;
  return collect(window, depth_mm, camera, options, [&](int u, int v) { return mask.at<uint8_t>(v, u) != 0; });
}

RegionPoints label_points(const cv::Mat& label, int id, const cv::Rect& box, const cv::Mat& depth_mm,
                          const Camera& camera, const RegionPointsOptions& options) {
  check_inputs(label, "label map", depth_mm, camera);
  const cv::Rect window = box & cv::Rect(0, 0, label.cols, label.rows);
  return collect(window, depth_mm, camera, options, [&](int u, int v) { return label.at<uint8_t>(v, u) == id; });
}

}  // namespace affctx::arm
