#include "datasets/preprocess.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace affctx::datasets {

DepthMode parse_depth_mode(const std::string& text) {
  if (text == "minmax") return DepthMode::kMinMax;
  if (text == "fixed") return DepthMode::kFixed;
  if (text == "table") return DepthMode::kTable;
  throw std::invalid_argument("unknown depth mode '" + text + "' (expected minmax, fixed or table)");
}

std::string depth_mode_name(DepthMode mode) {
  switch (mode) {
    case DepthMode::kMinMax: return "minmax";
    case DepthMode::kFixed: return "fixed";
    case DepthMode::kTable: return "table";
  }
  return "?";
}

namespace {

// Missing: 0 (Kinect) or NaN (re-saved float maps); valid = finite and positive.
bool valid_depth(float d) { return std::isfinite(d) && d > 0.f; }

}  // namespace

TablePlane fit_table_plane(const cv::Mat& depth_mm) {
  if (depth_mm.type() != CV_32F) throw std::invalid_argument("fit_table_plane: depth must be CV_32F millimetres");
  constexpr int kStep = 4, kMinSamples = 50;
  std::vector<cv::Vec3f> samples;  // x, y, z
  for (int r = 0; r < depth_mm.rows; r += kStep) {
    const float* row = depth_mm.ptr<float>(r);
    for (int c = 0; c < depth_mm.cols; c += kStep)
      if (valid_depth(row[c])) samples.push_back({static_cast<float>(c), static_cast<float>(r), row[c]});
  }
  TablePlane plane;
  if (static_cast<int>(samples.size()) < kMinSamples) return plane;
  // Normal equations in double about the image centre (well conditioned): [x - cx, y - cy, 1] . [a b c'] = z.
  const double cx = depth_mm.cols / 2.0, cy = depth_mm.rows / 2.0;
  // The first fit takes every sample; each refit only those within `band` of the median residual of the plane
  // before it. The band is centred on the median: the table is most of the frame, so the median sits on it even
  // while the plane is still pulled towards the object.
  constexpr double kEverySample = std::numeric_limits<double>::infinity();
  std::vector<float> residual(samples.size()), sorted;
  for (const double band : {kEverySample, 30.0, 15.0, 8.0, 8.0}) {
    double centre = 0;
    if (band != kEverySample) {
      for (size_t i = 0; i < samples.size(); ++i)
        residual[i] =
            static_cast<float>(samples[i][2] - (plane.a * samples[i][0] + plane.b * samples[i][1] + plane.c));
      sorted = residual;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      centre = sorted[sorted.size() / 2];
    }
    cv::Matx33d ata = cv::Matx33d::zeros();
    cv::Vec3d atz(0, 0, 0);
    int used = 0;
    for (size_t i = 0; i < samples.size(); ++i) {
      if (band != kEverySample && std::abs(residual[i] - centre) > band) continue;
      const cv::Vec3d v(samples[i][0] - cx, samples[i][1] - cy, 1.0);
      ata += v * v.t();
      atz += v * static_cast<double>(samples[i][2]);
      ++used;
    }
    cv::Vec3d solution;
    if (used < kMinSamples || !cv::solve(ata, atz, solution, cv::DECOMP_CHOLESKY)) {
      plane.inliers = 0;  // too few samples left in the band, or all of them on one line
      return plane;
    }
    plane.a = solution[0];
    plane.b = solution[1];
    plane.c = solution[2] - solution[0] * cx - solution[1] * cy;
    plane.inliers = used;
  }
  return plane;
}

cv::Mat normalize_depth(const cv::Mat& depth, const PreprocessOptions& options, bool* table_found) {
  if (depth.type() != CV_16U && depth.type() != CV_32F)
    throw std::invalid_argument("normalize_depth: depth must be CV_16U or CV_32F");
  cv::Mat mm;
  depth.convertTo(mm, CV_32F);
  if (table_found) *table_found = true;
  if (options.depth_mode == DepthMode::kTable) {
    if (!(options.table_max_height_mm > 0.f))
      throw std::invalid_argument("normalize_depth: the table height range must be > 0 mm (got " +
                                  std::to_string(options.table_max_height_mm) + ")");
    const TablePlane plane = fit_table_plane(mm);
    const float per_mm = 255.f / options.table_max_height_mm;
    cv::Mat out(mm.size(), CV_32F, cv::Scalar(0));
    if (plane.inliers == 0) {
      if (table_found) *table_found = false;
      return out;
    }
    for (int r = 0; r < mm.rows; ++r) {
      const float* in_row = mm.ptr<float>(r);
      float* out_row = out.ptr<float>(r);
      for (int c = 0; c < mm.cols; ++c) {
        if (!valid_depth(in_row[c])) continue;
        const double height = plane.a * c + plane.b * r + plane.c - in_row[c];
        out_row[c] = std::clamp(static_cast<float>(height) * per_mm, 0.f, 255.f);
      }
    }
    return out;
  }

  float lo = options.fixed_min_mm, hi = options.fixed_max_mm;
  if (options.depth_mode == DepthMode::kMinMax) {
    lo = std::numeric_limits<float>::max();
    hi = std::numeric_limits<float>::lowest();
    for (int r = 0; r < mm.rows; ++r) {
      const float* row = mm.ptr<float>(r);
      for (int c = 0; c < mm.cols; ++c) {
        if (valid_depth(row[c])) {
          lo = std::min(lo, row[c]);
          hi = std::max(hi, row[c]);
        }
      }
    }
  } else if (!(hi > lo)) {
    throw std::invalid_argument("normalize_depth: the fixed depth range is empty (" + std::to_string(lo) +
                                " .. " + std::to_string(hi) + " mm)");
  }
  const float range = hi - lo;
  cv::Mat out(mm.size(), CV_32F);
  for (int r = 0; r < mm.rows; ++r) {
    const float* in_row = mm.ptr<float>(r);
    float* out_row = out.ptr<float>(r);
    for (int c = 0; c < mm.cols; ++c) {
      const float d = in_row[c];
      out_row[c] = !valid_depth(d) || !(range > 0.f) ? 0.f : std::clamp((d - lo) / range * 255.f, 0.f, 255.f);
    }
  }
  return out;
}

cv::Mat make_rgbd_input(const cv::Mat& bgr, const cv::Mat& depth, const PreprocessOptions& options,
                        bool* table_found) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("make_rgbd_input: colour must be CV_8UC3");
  if (bgr.size() != depth.size()) throw std::invalid_argument("make_rgbd_input: colour and depth sizes differ");
  const cv::Mat depth_255 = normalize_depth(depth, options, table_found);
  cv::Mat out(bgr.size(), CV_32FC3);
  for (int r = 0; r < bgr.rows; ++r) {
    const cv::Vec3b* in_row = bgr.ptr<cv::Vec3b>(r);
    const float* depth_row = depth_255.ptr<float>(r);
    cv::Vec3f* out_row = out.ptr<cv::Vec3f>(r);
    for (int c = 0; c < bgr.cols; ++c) {
      out_row[c] = {depth_row[c] - kDepthMean, in_row[c][1] - kGreenMean, in_row[c][2] - kRedMean};
    }
  }
  return out;
}

float resize_scale(int width, int height, const PreprocessOptions& options) {
  if (width <= 0 || height <= 0 || options.shorter_side <= 0 || options.max_side <= 0)
    throw std::invalid_argument("resize_scale: sizes must be positive");
  const float shorter = static_cast<float>(std::min(width, height));
  const float longer = static_cast<float>(std::max(width, height));
  float scale = options.shorter_side / shorter;
  if (std::round(longer * scale) > options.max_side) scale = options.max_side / longer;
  return scale;
}

cv::Size scaled_size(int width, int height, float scale) {
  return {std::max(1, static_cast<int>(std::lround(width * scale))),
          std::max(1, static_cast<int>(std::lround(height * scale)))};
}

cv::Mat resize_image(const cv::Mat& image, cv::Size size) {
  if (image.size() == size) return image.clone();
  cv::Mat out;
  cv::resize(image, out, size, 0, 0, cv::INTER_LINEAR);
  return out;
}

cv::Mat resize_labels(const cv::Mat& labels, cv::Size size) {
  if (labels.size() == size) return labels.clone();
  cv::Mat out;
  // INTER_NEAREST_EXACT samples pixel centres symmetrically; plain INTER_NEAREST shifts maps by half a pixel.
  cv::resize(labels, out, size, 0, 0, cv::INTER_NEAREST_EXACT);
  return out;
}

Box tight_box(const cv::Mat& label) {
  int x1 = label.cols, y1 = label.rows, x2 = -1, y2 = -1;
  for (int r = 0; r < label.rows; ++r) {
    const uint8_t* row = label.ptr<uint8_t>(r);
    for (int c = 0; c < label.cols; ++c) {
      if (row[c] != 0) {
        x1 = std::min(x1, c);
        x2 = std::max(x2, c);
        y1 = std::min(y1, r);
        y2 = std::max(y2, r);
      }
    }
  }
  if (x2 < 0) return {0.f, 0.f, 0.f, 0.f};
  return {static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(x2 + 1), static_cast<float>(y2 + 1)};
}

Box scale_box(const Box& box, float scale) {
  return {box[0] * scale, box[1] * scale, box[2] * scale, box[3] * scale};
}

Box flip_box(const Box& box, int width) {
  return {static_cast<float>(width) - box[2], box[1], static_cast<float>(width) - box[0], box[3]};
}

std::array<float, 7> attributes_present(const cv::Mat& label) {
  std::array<float, 7> attributes{};
  for (int r = 0; r < label.rows; ++r) {
    const uint8_t* row = label.ptr<uint8_t>(r);
    for (int c = 0; c < label.cols; ++c) {
      if (row[c] >= 1 && row[c] <= 7) attributes[row[c] - 1] = 1.f;
    }
  }
  return attributes;
}

Tensor image_to_tensor(const cv::Mat& image) {
  if (image.type() != CV_32FC3) throw std::invalid_argument("image_to_tensor: image must be CV_32FC3");
  const int h = image.rows, w = image.cols;
  Tensor tensor(Shape{3, h, w});
  float* out = tensor.data();
  const size_t plane = static_cast<size_t>(h) * w;
  for (int r = 0; r < h; ++r) {
    const cv::Vec3f* row = image.ptr<cv::Vec3f>(r);
    for (int c = 0; c < w; ++c) {
      for (int k = 0; k < 3; ++k) out[k * plane + static_cast<size_t>(r) * w + c] = row[c][k];
    }
  }
  return tensor;
}

cv::Mat tensor_to_image(const Tensor& tensor) {
  if (tensor.dim() != 3 || tensor.size(0) != 3) throw std::invalid_argument("tensor_to_image: expected [3, H, W]");
  const int h = static_cast<int>(tensor.size(1)), w = static_cast<int>(tensor.size(2));
  cv::Mat image(h, w, CV_32FC3);
  const float* in = tensor.data();
  const size_t plane = static_cast<size_t>(h) * w;
  for (int r = 0; r < h; ++r) {
    cv::Vec3f* row = image.ptr<cv::Vec3f>(r);
    for (int c = 0; c < w; ++c) {
      for (int k = 0; k < 3; ++k) row[c][k] = in[k * plane + static_cast<size_t>(r) * w + c];
    }
  }
  return image;
}

}  // namespace affctx::datasets
