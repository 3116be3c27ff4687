// MATLAB .mat files of the UMD dataset: v5 read and written with matio, the HDF5-based v7.3 written with matio and
// read through HDF5 directly (datasets/hdf5_file.h).
// label.mat holds gt_label, uint8 480x640 with values 0..7; label_rank.mat holds gt_label, 480x640x7 ranks
// (0 = absent, 1 = top). MATLAB stores arrays column-major; these functions hand back row-major cv::Mat.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace affctx::datasets {

enum class MatVersion { kV5, kV73 };

// The variable name both UMD .mat files use.
constexpr const char* kGtLabelVariable = "gt_label";

// Reads gt_label from a label.mat as a CV_8U rows x cols map. Any numeric MATLAB class is accepted (the values
// must be integers 0..7); rows/cols <= 0 accept any size. Throws std::runtime_error naming the file when it is
// missing or unreadable, lacks gt_label, or has the wrong size, class or values.
cv::Mat read_label_mat(const std::string& path, int rows = 480, int cols = 640);

// Reads gt_label from a label_rank.mat as 7 CV_8U rows x cols maps (index k-1 holds affordance k's ranks,
// integers 0..255). Same checks as read_label_mat.
std::vector<cv::Mat> read_rank_mat(const std::string& path, int rows = 480, int cols = 640);

// Writes a CV_8U label map as gt_label (uint8, rows x cols), atomically, zlib-compressed.
void write_label_mat(const std::string& path, const cv::Mat& label, MatVersion version = MatVersion::kV5);
// Writes 7 CV_8U rank maps as gt_label (uint8, rows x cols x 7), atomically, zlib-compressed.
void write_rank_mat(const std::string& path, const std::vector<cv::Mat>& ranks,
                    MatVersion version = MatVersion::kV5);

}  // namespace affctx::datasets
