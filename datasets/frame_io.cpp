#include "datasets/frame_io.h"

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "datasets/image_file.h"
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

cv::Mat read_colour(const std::string& path) {
  return rethrow_as_bad_frame(path, [&] { return read_image_file(path, cv::IMREAD_COLOR, "the colour image"); });
}

cv::Mat read_depth(const std::string& path) {
  const cv::Mat depth =
      rethrow_as_bad_frame(path, [&] { return read_image_file(path, cv::IMREAD_UNCHANGED, "the depth map"); });
  if (depth.type() != CV_16U) {
    throw BadFrameError(path, "'" + path + "': depth must be a single-channel 16-bit PNG, got " +
                                  std::to_string(depth.channels()) + " channel(s) of " +
                                  std::to_string(depth.elemSize1() * 8) + " bits");
  }
  return depth;
}

}  // namespace

cv::Mat read_label_file(const std::string& path, int width, int height) {
  return rethrow_as_bad_frame(path, [&] { return read_label_mat(path, height, width); });
}

std::vector<cv::Mat> read_rank_file(const std::string& path, int width, int height) {
  return rethrow_as_bad_frame(path, [&] { return read_rank_mat(path, height, width); });
}

RgbdImage read_rgbd(const std::string& rgb_path, const std::string& depth_path) {
  RgbdImage image;
  image.bgr = read_colour(rgb_path);
  image.depth = read_depth(depth_path);
  check_size(depth_path, image.depth, image.bgr.cols, image.bgr.rows,
             "the depth map (it must match its colour image)");
  return image;
}

void write_image_atomically(const std::filesystem::path& path, const cv::Mat& image, const std::vector<int>& params) {
  if (!path.parent_path().empty()) std::filesystem::create_directories(path.parent_path());
  write_atomically(path, [&](const std::filesystem::path& temp) {
    if (!cv::imwrite(temp.string(), image, params)) throw std::runtime_error("cannot write '" + path.string() + "'");
  });
}

RawFrame read_raw_frame(const FramePaths& paths, int width, int height) {
  RawFrame frame;
  frame.bgr = read_colour(paths.rgb);
  check_size(paths.rgb, frame.bgr, width, height, "the colour image");
  frame.depth = read_depth(paths.depth);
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
  write_image_atomically(paths.rgb, frame.bgr, {cv::IMWRITE_JPEG_QUALITY, 95});
  write_image_atomically(paths.depth, frame.depth);
  write_label_mat(paths.label, frame.label, mat_version);
  write_rank_mat(paths.label_rank, frame.ranks, mat_version);
}

}  // namespace affctx::datasets
