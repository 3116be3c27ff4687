// The weighted F-measure WFb of Margolin, Zelnik-Manor and Tal ("How to evaluate foreground maps?", CVPR 2014),
// computed as the reference MATLAB code does, step by step as in docs/design/evaluation.md, all arithmetic in double.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>

namespace affctx::eval {

// The reference's parameters: β = 1, a 7x7 Gaussian with σ = 5, α = ln(0.5)/5, and MATLAB's eps.
inline constexpr double kWfbBeta = 1.0;
inline constexpr int kWfbWindow = 7;
inline constexpr double kWfbSigma = 5.0;
inline constexpr double kWfbEps = 2.220446049250313e-16;

// Exact Euclidean distance transform of a mask with the nearest foreground pixel, as MATLAB's bwdist.
// squared_distance: CV_32S, the squared distance to the nearest foreground pixel (0 on foreground);
// nearest: CV_32S, that pixel's row-major index y * cols + x (itself on foreground). Both -1 when the
// mask has no foreground. Among equally near pixels one is chosen (bwdist does not specify which either).
struct NearestForeground {
  cv::Mat squared_distance;
  cv::Mat nearest;
};
// mask: CV_8UC1, non-zero = foreground.
NearestForeground nearest_foreground(const cv::Mat& mask);

// WFb(FG, GT). foreground: CV_32FC1 or CV_64FC1 with values in [0, 1] (binary or continuous), or CV_8UC1 read
// as a binary mask (non-zero = 1); ground_truth: CV_8UC1, non-zero = object; same size.
// Returns no value for an empty ground truth (the reference yields NaN there; callers skip the image).
// Throws std::invalid_argument on a size or type mismatch and on foreground values outside [0, 1] or NaN.
std::optional<double> weighted_fmeasure(const cv::Mat& foreground, const cv::Mat& ground_truth);

}  // namespace affctx::eval
