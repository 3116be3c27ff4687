#include "datasets/frame_io.h"

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "datasets/atomic_file.h"
#include "datasets/mat_io.h"

namespace affctx::datasets {

namespace {

std::string size_str(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

void check_exists(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw BadFrameError(path, "'" + path + "': missing file");
}

void check_size(const std::string& path, const cv::Mat& m, int width, int height, const char* what) {
  if (m.cols != width || m.rows != height) {
    throw BadFrameError(path, "'" + path + "': " + what + " is " + size_str(m.cols, m.rows) + ", expected " +
                                  size_str(width, height));
  }
}

// Turns a matio/size error into a BadFrameError for that file.
template <typename F>
auto rethrow_as_bad_frame(const std::string& path, F&& read) {
  check_exists(path);
  try {
    return read();
  } catch (const BadFrameError&) {
    throw;
  } catch (const std::exception& e) {
    throw BadFrameError(path, e.what());
  }
}

}  // namespace

cv::Mat read_label_file(const std::string& path, int width, int height) {
  return rethrow_as_bad_frame(path, [&] { return read_label_mat(path, height, width); });
}

std::vector<cv::Mat> read_rank_file(const std::string& path, int width, int height) {
  return rethrow_as_bad_frame(path, [&] { return read_rank_mat(path, height, width); });
}

RawFrame read_raw_frame(const FramePaths& paths, int width, int height) {
  RawFrame frame;
  check_exists(paths.rgb);
  frame.bgr = cv::imread(paths.rgb, cv::IMREAD_COLOR);
  if (frame.bgr.empty()) throw BadFrameError(paths.rgb, "'" + paths.rgb + "': cannot decode the colour image");
  check_size(paths.rgb, frame.bgr, width, height, "the colour image");

  check_exists(paths.depth);
  frame.depth = cv::imread(paths.depth, cv::IMREAD_UNCHANGED);
  if (frame.depth.empty()) throw BadFrameError(paths.depth, "'" + paths.depth + "': cannot decode the depth image");
  if (frame.depth.type() != CV_16U) {
    throw BadFrameError(paths.depth, "'" + paths.depth + "': depth must be a single-channel 16-bit PNG, got " +
                                         std::to_string(frame.depth.channels()) + " channel(s) of " +
                                         std::to_string(frame.depth.elemSize1() * 8) + " bits");
  }
  check_size(paths.depth, frame.depth, width, height, "the depth map");

  frame.label = read_label_file(paths.label, width, height);
  // One object per UMD frame: an empty label map is a broken annotation, not a frame of background.
  if (cv::countNonZero(frame.label) == 0)
    throw BadFrameError(paths.label, "'" + paths.label + "': gt_label has no object pixels");
  frame.ranks = read_rank_file(paths.label_rank, width, height);
  return frame;
}

void write_raw_frame(const FramePaths& paths, const RawFrame& frame, MatVersion mat_version) {
  std::filesystem::create_directories(std::filesystem::path(paths.rgb).parent_path());
  const auto write_image = [](const std::string& path, const cv::Mat& image, const std::vector<int>& params) {
    write_atomically(path, [&](const std::string& temp) {
      if (!cv::imwrite(temp, image, params)) throw std::runtime_error("cannot write '" + path + "'");
    });
  };
  write_image(paths.rgb, frame.bgr, {cv::IMWRITE_JPEG_QUALITY, 95});
  write_image(paths.depth, frame.depth, {});
  write_label_mat(paths.label, frame.label, mat_version);
  write_rank_mat(paths.label_rank, frame.ranks, mat_version);
}

}  // namespace affctx::datasets
