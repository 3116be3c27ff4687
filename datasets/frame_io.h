// One UMD frame as it is on disk: colour, depth, label map and rank maps, read and checked together. Every
// failure is a BadFrameError that names the offending file, so a loader can either stop or skip the frame.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "datasets/mat_io.h"
#include "datasets/umd_format.h"

namespace affctx::datasets {

// A frame that cannot be used: the message names the file and says what is wrong with it.
class BadFrameError : public std::runtime_error {
 public:
  BadFrameError(std::string file, const std::string& what) : std::runtime_error(what), file_(std::move(file)) {}
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

struct RawFrame {
  cv::Mat bgr;                 // CV_8UC3 HxW
  cv::Mat depth;               // CV_16U HxW, millimetres, 0 = missing
  cv::Mat label;               // CV_8U HxW, 0..7
  std::vector<cv::Mat> ranks;  // 7 x CV_8U HxW, index k-1 = affordance k, 0 = absent, 1 = top rank
};

// A colour image and its registered depth map, of any size (what a camera gives): the colour decoded as BGR, the
// depth a single-channel 16-bit PNG in millimetres of the same size. Throws BadFrameError naming the file.
struct RgbdImage {
  cv::Mat bgr;    // CV_8UC3
  cv::Mat depth;  // CV_16U, millimetres, 0 = missing
};
RgbdImage read_rgbd(const std::string& rgb_path, const std::string& depth_path);

// Writes an image with cv::imwrite (format from the extension) atomically, creating the folder; throws
// std::runtime_error naming the file.
void write_image_atomically(const std::filesystem::path& path, const cv::Mat& image, const std::vector<int>& params = {});

// Reads and checks the four files of a frame; each must be width x height (the real dataset: 640x480).
// Throws BadFrameError naming the file that is missing, corrupt, of the wrong size or type, lacks gt_label, or
// whose gt_label has no object pixels (every UMD frame shows one object).
RawFrame read_raw_frame(const FramePaths& paths, int width = kUmdWidth, int height = kUmdHeight);

// Reads only the label map (for statistics and full-resolution evaluation), with the same checks.
cv::Mat read_label_file(const std::string& path, int width = kUmdWidth, int height = kUmdHeight);
std::vector<cv::Mat> read_rank_file(const std::string& path, int width = kUmdWidth, int height = kUmdHeight);

// Writes the four files of a frame atomically (colour as JPEG quality 95, depth as 16-bit PNG, .mat as v5
// unless asked for v7.3); creates the tool folder. Throws std::runtime_error naming the file on failure.
void write_raw_frame(const FramePaths& paths, const RawFrame& frame, MatVersion mat_version);

}  // namespace affctx::datasets
