// RGB-D preprocessing of the paper ("Data Preprocessing and Training"), as pure image functions:
//   1. the blue channel is replaced by depth normalised to [0, 255] (missing or NaN depth -> 0);
//   2. the channel means are subtracted: depth 144, green 115.95, red 122.77 (the public code's BGR means);
//   3. the image is resized so its shorter side is `shorter_side` but its longer side at most `max_side`
//      (bilinear for the image, nearest neighbour for label and rank maps);
//   4. optionally flipped left-right, boxes and maps with it.
// The network input is a [3, H, W] float tensor in channel order (depth, green, red).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "autograd/tensor.h"

namespace affctx::datasets {

// How depth (millimetres) becomes [0, 255]. The paper does not say; the default is per-image min-max over the
// valid pixels, which needs no knowledge of the camera's working range and keeps the whole 0..255 range for the
// scene in view (a table at 0.6-1.0 m). kFixed maps [fixed_min_mm, fixed_max_mm] linearly and clamps outside,
// so equal depths give equal values across frames. kTable (a departure: the paper maps depth itself) fits the
// table plane to the valid pixels of each frame and maps the height above it, [0, table_max_height_mm], to
// [0, 255]: a part's value is then its height, wherever it lies on a tilted table and whatever the camera distance.
enum class DepthMode { kMinMax, kFixed, kTable };
DepthMode parse_depth_mode(const std::string& text);  // "minmax" | "fixed" | "table"; throws std::invalid_argument
std::string depth_mode_name(DepthMode mode);

struct PreprocessOptions {
  int shorter_side = 600;  // public code: 600
  int max_side = 1000;     // public code: 1000
  DepthMode depth_mode = DepthMode::kMinMax;
  float fixed_min_mm = 400.f;
  float fixed_max_mm = 1400.f;
  float table_max_height_mm = 160.f;
};

// The plane z = a x + b y + c (millimetres over pixel coordinates) that the most pixels of a depth map lie on.
struct TablePlane {
  double a = 0, b = 0, c = 0;
  int inliers = 0;  // valid pixels within the final inlier band (of the subsampled grid the fit used)
};
// depth_mm: CV_32F, 0 or NaN missing. Least squares over the valid pixels of every 4th row and column, then four
// refits on the samples within 30, 15, 8 and 8 mm of the median residual (the table is most of a UMD frame, so
// the median stays on it while the object above it still pulls the plane). Fewer than 50 valid samples, or a
// degenerate set of them (all on one line): inliers = 0, and the plane is not to be used.
TablePlane fit_table_plane(const cv::Mat& depth_mm);

// The means subtracted from channels (depth, green, red).
constexpr float kDepthMean = 144.f;
constexpr float kGreenMean = 115.95f;
constexpr float kRedMean = 122.77f;

// depth: CV_16U (0 = missing) or CV_32F (0 or NaN = missing) HxW, millimetres -> CV_32F HxW in [0, 255], missing
// -> 0. In min-max mode the nearest valid pixel maps to 0 and the farthest to 255 (all valid pixels at one depth:
// 0). In table mode a pixel's value is its height above fit_table_plane() scaled by 255 / table_max_height_mm and
// clamped (below the table: 0); a frame whose plane cannot be fitted maps to all 0, as if no depth were valid.
// Throws std::invalid_argument on another type, a fixed range that is empty or a table height that is not > 0.
// A non-null `table_found` is set to whether table mode found its plane (always true in the other modes).
cv::Mat normalize_depth(const cv::Mat& depth, const PreprocessOptions& options, bool* table_found = nullptr);

// bgr: CV_8UC3 HxW, depth as above -> CV_32FC3 HxW with channels (depth - 144, G - 115.95, R - 122.77).
cv::Mat make_rgbd_input(const cv::Mat& bgr, const cv::Mat& depth, const PreprocessOptions& options,
                        bool* table_found = nullptr);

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

// The affordances present in a label map, as the 7-entry attribute vector (entry k-1 = label k present).
std::array<float, 7> attributes_present(const cv::Mat& label);

// CV_32FC3 HxW -> [3, H, W] tensor, channel c of the tensor = channel c of the image.
Tensor image_to_tensor(const cv::Mat& image);
// [3, H, W] -> CV_32FC3 HxW (the inverse).
cv::Mat tensor_to_image(const Tensor& tensor);

}  // namespace affctx::datasets
