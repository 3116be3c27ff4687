// RGB-D preprocessing of the paper ("Data Preprocessing and Training"), as pure image functions:
//   1. the blue channel is replaced by depth normalised to [0, 255] (missing or NaN depth -> 0);
//   2. the channel means are subtracted: depth 144, green 115.95, red 122.77 (the public code's BGR means);
//   3. the image is resized so its shorter side is `shorter_side` but its longer side at most `max_side`
//      (bilinear for the image, nearest neighbour for label and rank maps);
//   4. optionally flipped left-right, boxes and maps with it.
// The network input is a [3, H, W] float tensor in channel order (depth, green, red).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "autograd/tensor.h"
#include "core/camera_intrinsics.h"

namespace affctx::datasets {

// How depth (millimetres) becomes [0, 255]. The paper does not say; the default is per-image min-max over the
// valid pixels, which needs no knowledge of the camera's working range and keeps the whole 0..255 range for the
// scene in view (a table at 0.6-1.0 m). kFixed maps [fixed_min_mm, fixed_max_mm] linearly and clamps outside,
// so equal depths give equal values across frames. kTable (a departure: the paper maps depth itself) maps the
// height above the support plane under the object (fit_support_plane), [0, table_max_height_mm], to [0, 255]: a
// part's value is then its height above what it lies on, however that is tilted and whatever the camera distance.
enum class DepthMode { kMinMax, kFixed, kTable };
DepthMode parse_depth_mode(const std::string& text);  // "minmax" | "fixed" | "table"; throws std::invalid_argument
std::string depth_mode_name(DepthMode mode);

// Pinhole intrinsics of the depth camera in pixels, at the depth map's own resolution. Pixel (u, v) is the integer
// column and row index, and its centre is the point (u, v): cx = 319.5 is the centre of a 640-wide image (no
// half-pixel offset is added anywhere). The defaults are the Kinect's at 640x480.
struct PreprocessOptions {
  int shorter_side = 600;  // public code: 600
  int max_side = 1000;     // public code: 1000
  DepthMode depth_mode = DepthMode::kMinMax;
  float fixed_min_mm = 400.f;
  float fixed_max_mm = 1400.f;
  float table_max_height_mm = 160.f;
  CameraIntrinsics intrinsics;  // table mode only; for frames of the size the loader expects
};

// A plane in camera coordinates (millimetres; X right, Y down, Z along the optical axis): the points X with
// normal . X + offset_mm = 0. The unit normal points to the camera's side, so offset_mm > 0 is the camera's
// distance from the plane and normal . X + offset_mm is a point's height above it.
struct SupportPlane {
  cv::Vec3d normal{0, 0, 0};
  double offset_mm = 0;
  int inliers = 0;     // samples (of the subsampled grid the fit used) within the final inlier band; 0: no plane
  int candidates = 0;  // planes found in the frame, the support among them
  bool found() const { return inliers > 0; }
};

// The plane that the object in view stands on, from a depth map alone. depth_mm: CV_32F, 0 or NaN missing, the
// camera's z (not the range along the ray). The valid pixels of every (width / 160)-th row and column (4th at 640
// wide) are back-projected with `k`; RANSAC (fixed seed: the same map always gives the same plane) finds up to 4
// planes in turn, each refitted by least squares and holding at least 3% of the samples (and 50), the inlier band
// widening with depth like Kinect noise (max(6 mm, 1% of z)). The support is, among the planes facing the camera
// by more than 15 degrees, the one most of the plane samples nearest the image centre lie on (the nearest 2% of
// all samples), or nearest the centre of `roi` when given: no gravity direction is known in camera coordinates,
// so "under the object" can only be "around where the object is". A winner lying within 10 mm of a larger plane
// where it was voted for (a blade flat on the table) gives way to that plane. Fewer than 50 valid samples, or no
// plane facing the camera: found() is false. Throws std::invalid_argument on another type, fx or fy <= 0, an
// empty roi.
SupportPlane fit_support_plane(const cv::Mat& depth_mm, const CameraIntrinsics& k, const cv::Rect* roi = nullptr);

// fit_support_plane in two steps, so a frame's planes are found once and the support under each object in it is
// chosen from them: find_planes is the RANSAC (the expensive part), choose_support the vote around `roi` (nullptr:
// the image centre). choose_support(find_planes(d, k), roi) == fit_support_plane(d, k, roi).
struct PlaneCandidates {
  CameraIntrinsics intrinsics;  // that back-projected the depth
  cv::Size size;                // of the depth map
  struct Fit;                   // the sample grid, the planes and their inliers (preprocess.cpp)
  std::shared_ptr<const Fit> fit;
};
PlaneCandidates find_planes(const cv::Mat& depth_mm, const CameraIntrinsics& k);
SupportPlane choose_support(const PlaneCandidates& candidates, const cv::Rect* roi = nullptr);

// Signed distance (mm) of pixel (u, v) at depth z_mm from the plane, positive on the camera's side.
double height_above(const SupportPlane& plane, const CameraIntrinsics& k, int u, int v, double z_mm);

// The means subtracted from channels (depth, green, red).
constexpr float kDepthMean = 144.f;
constexpr float kGreenMean = 115.95f;
constexpr float kRedMean = 122.77f;

// depth: CV_16U (0 = missing) or CV_32F (0 or NaN = missing) HxW, millimetres -> CV_32F HxW in [0, 255], missing
// -> 0. In min-max mode the nearest valid pixel maps to 0 and the farthest to 255 (all valid pixels at one depth:
// 0). In table mode a pixel's value is its height above fit_support_plane(depth, options.intrinsics), scaled by
// 255 / table_max_height_mm and clamped (below the plane: 0); a frame without a support plane maps to all 0, as if
// no depth were valid.
// Throws std::invalid_argument on another type, a fixed range that is empty or a table height that is not > 0.
// A non-null `table_found` is set to whether table mode found its support plane (always true in the other modes);
// a non-null `planes` gets table mode's plane candidates (left as it is in the other modes), for the arm's geometry.
cv::Mat normalize_depth(const cv::Mat& depth, const PreprocessOptions& options, bool* table_found = nullptr,
                        PlaneCandidates* planes = nullptr);

// bgr: CV_8UC3 HxW, depth as above -> CV_32FC3 HxW with channels (depth - 144, G - 115.95, R - 122.77).
cv::Mat make_rgbd_input(const cv::Mat& bgr, const cv::Mat& depth, const PreprocessOptions& options,
                        bool* table_found = nullptr, PlaneCandidates* planes = nullptr);

// The factor that maps a width x height image to the configured size (shorter side, capped longer side).
float resize_scale(int width, int height, const PreprocessOptions& options);
// The size an image of width x height has after resize_scale: rounded to whole pixels, at least 1.
cv::Size scaled_size(int width, int height, float scale);

// Resizes an image (bilinear) or a label/rank map (nearest neighbour) to `size`.
cv::Mat resize_image(const cv::Mat& image, cv::Size size);
cv::Mat resize_labels(const cv::Mat& labels, cv::Size size);

// Box convention: x1, y1, x2, y2 in continuous pixel coordinates; a box covering columns a..b (inclusive) is
// [a, b + 1), so scaling multiplies all four by the factor and a flip in an image of width W maps x to W - x.
using Box = std::array<float, 4>;
// Tight box around the pixels of `label` (CV_8U) that are not 0; all zeros when there are none.
Box tight_box(const cv::Mat& label);
Box scale_box(const Box& box, float scale);
Box flip_box(const Box& box, int width);

// The window of a width x height frame that zooms `zoom` times onto `box` (original pixels): the frame's aspect
// ratio, centred on the box, widened where needed so that the box and a margin of an eighth of its size fit,
// shifted to lie inside the frame. zoom <= 1 gives the whole frame.
cv::Rect zoom_window(const Box& box, int width, int height, float zoom);

// The affordances present in a label map, as the 7-entry attribute vector (entry k-1 = label k present).
std::array<float, 7> attributes_present(const cv::Mat& label);

// CV_32FC3 HxW -> [3, H, W] tensor, channel c of the tensor = channel c of the image.
Tensor image_to_tensor(const cv::Mat& image);

// A preprocessed image (make_rgbd_input, or a window of one) as the network takes it: resized by resize_scale to the
// configured size, as a [3, H, W] tensor. `scale` is the factor applied, `size` the resized image's.
struct NetworkInput {
  Tensor image;
  float scale = 1;
  cv::Size size;
};
NetworkInput network_input(const cv::Mat& input, const PreprocessOptions& options);
// [3, H, W] -> CV_32FC3 HxW (the inverse).
cv::Mat tensor_to_image(const Tensor& tensor);

}  // namespace affctx::datasets
