#include "datasets/preprocess.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <random>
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

// Pixel (u, v) at depth z (the camera's z, not the range along the ray) -> camera coordinates, millimetres.
cv::Vec3d back_project(const CameraIntrinsics& k, double u, double v, double z_mm) {
  return {(u - k.cx) * z_mm / k.fx, (v - k.cy) * z_mm / k.fy, z_mm};
}

constexpr int kGridColumns = 160;     // the fit samples every (width / 160)-th row and column: 4th at 640x480
constexpr int kMinSamples = 50;       // fewer valid samples (or plane inliers) than this: no plane
constexpr int kMaxPlanes = 4;         // box top, table, wall, floor on a UMD frame
constexpr int kHypotheses = 500;
constexpr int kScoringSamples = 2000; // hypotheses are scored on a strided subset of at most this many samples
constexpr uint32_t kRansacSeed = 20240917u;
const double kMinFacing = std::sin(15.0 * CV_PI / 180.0);
// A plane needs 3% of the samples: the top of a turntable box that the tool hides in part can hold under 5%.
// Lower lets a tool's own flat face (a saw blade) become a plane and, near the centre, the support.
constexpr double kMinPlaneShare = 0.03;
constexpr double kNarrowBand = 0.6;   // the last refits keep samples within this fraction of the inlier band
constexpr double kVoterShare = 0.02;  // the support vote: the plane samples nearest the centre, 2% of all samples
// A plane within 10 mm of a larger one is a layer on it (a blade, a mat), not the support. A turntable plate
// thinner than that is taken for the table under it: its tool then reads up to 10 mm too high.
constexpr double kLayerMm = 10.0;

// Kinect depth noise grows with depth (about 1% at a metre, with quantisation); 6 mm keeps near samples in band.
double inlier_band_mm(double z_mm) { return std::max(6.0, 0.01 * z_mm); }

struct Sample {
  cv::Vec3d point;     // camera coordinates, mm
  int cell_u, cell_v;  // in the grid; the pixel is (cell_u, cell_v) * step
};

// The valid samples of a depth map on a regular grid of its pixels, and which sample each cell holds.
struct SampleGrid {
  int step = 1, cols = 0, rows = 0;
  std::vector<Sample> samples;
  std::vector<int> at;  // rows x cols: the index of the cell's sample, -1 where the depth is missing
};

SampleGrid sample_grid(const cv::Mat& depth_mm, const CameraIntrinsics& k) {
  SampleGrid grid;
  grid.step = std::max(1, depth_mm.cols / kGridColumns);
  grid.cols = (depth_mm.cols + grid.step - 1) / grid.step;
  grid.rows = (depth_mm.rows + grid.step - 1) / grid.step;
  grid.at.assign(static_cast<size_t>(grid.cols) * grid.rows, -1);
  grid.samples.reserve(grid.at.size());  // one allocation: page faults on growing buffers cost milliseconds
  for (int gv = 0; gv < grid.rows; ++gv) {
    const float* row = depth_mm.ptr<float>(gv * grid.step);
    for (int gu = 0; gu < grid.cols; ++gu) {
      const float z = row[gu * grid.step];
      if (!valid_depth(z)) continue;
      grid.at[static_cast<size_t>(gv) * grid.cols + gu] = static_cast<int>(grid.samples.size());
      grid.samples.push_back({back_project(k, gu * grid.step, gv * grid.step, z), gu, gv});
    }
  }
  return grid;
}

struct Plane {
  cv::Vec3d normal;  // unit, towards the camera
  double offset;     // normal . X + offset = 0
  cv::Vec3d centroid;
};

double signed_distance(const Plane& plane, const cv::Vec3d& x) { return plane.normal.dot(x) + plane.offset; }

// Seen at more than 15 degrees from edge-on: offset is the camera's distance from the plane, so offset / |centroid|
// is the cosine between the normal and the line of sight to the plane's centroid.
bool faces_camera(const Plane& plane) { return plane.offset > kMinFacing * cv::norm(plane.centroid); }

bool within_band(const Plane& plane, const cv::Vec3d& x, double band_scale) {
  return std::abs(signed_distance(plane, x)) <= band_scale * inlier_band_mm(x[2]);
}

// Total least squares: the plane through the centroid normal to the direction of least spread, its normal
// pointed to the camera's side (the origin at a positive height). False when the samples are (nearly) collinear,
// so that no plane is defined by them.
bool fit_least_squares(const std::vector<Sample>& samples, const std::vector<int>& indices, Plane* plane) {
  if (static_cast<int>(indices.size()) < 3) return false;
  cv::Vec3d centroid(0, 0, 0);
  for (const int i : indices) centroid += samples[i].point;
  centroid *= 1.0 / static_cast<double>(indices.size());
  cv::Matx33d scatter = cv::Matx33d::zeros();
  for (const int i : indices) {
    const cv::Vec3d d = samples[i].point - centroid;
    scatter += d * d.t();
  }
  cv::Mat eigenvalues, eigenvectors;  // descending; rows are the vectors
  cv::eigen(cv::Mat(scatter), eigenvalues, eigenvectors);
  if (!(eigenvalues.at<double>(1) > 1e-9 * eigenvalues.at<double>(0))) return false;
  plane->normal = cv::normalize(
      cv::Vec3d(eigenvectors.at<double>(2, 0), eigenvectors.at<double>(2, 1), eigenvectors.at<double>(2, 2)));
  plane->offset = -plane->normal.dot(centroid);
  plane->centroid = centroid;
  if (plane->offset < 0) {
    plane->normal = -plane->normal;
    plane->offset = -plane->offset;
  }
  return true;
}

// The samples among `candidates` within `band_scale` inlier bands of the plane, in the order of `candidates`.
std::vector<int> inliers_of(const Plane& plane, const std::vector<Sample>& samples, const std::vector<int>& candidates,
                            double band_scale) {
  std::vector<int> inliers;
  for (const int i : candidates)
    if (within_band(plane, samples[i].point, band_scale)) inliers.push_back(i);
  return inliers;
}

// Least-squares refits on the samples of `candidates` within `band_scale` bands of the plane, until their number
// stops changing (at most 4). False when they are (nearly) collinear.
bool refit_until_stable(const std::vector<Sample>& samples, const std::vector<int>& candidates, double band_scale,
                        Plane* plane) {
  size_t previous = 0;
  for (int round = 0; round < 4; ++round) {
    const std::vector<int> inliers = inliers_of(*plane, samples, candidates, band_scale);
    if (round > 0 && inliers.size() == previous) break;
    previous = inliers.size();
    if (!fit_least_squares(samples, inliers, plane)) return false;
  }
  return true;
}

// The best of kHypotheses planes, each through a random sample of `remaining` and two random neighbours of it
// (within a tenth of the grid's width) that are not yet taken, by inliers among a strided subset of `remaining`.
// Neighbours: three samples drawn from the whole frame lie on one surface too rarely when that surface (the top of
// a box) holds a tenth of them. False when every draw failed (collinear samples, or no free neighbours).
bool ransac_hypothesis(const SampleGrid& grid, const std::vector<int>& remaining, const std::vector<uint8_t>& taken,
                       std::mt19937& rng, Plane* best) {
  const size_t n = remaining.size();
  const size_t stride = std::max<size_t>(1, n / kScoringSamples);
  const int reach = std::max(2, grid.cols / 10);
  const uint32_t width = 2 * reach + 1;
  int best_count = -1;
  for (int h = 0; h < kHypotheses; ++h) {
    // rng() % n rather than std::uniform_int_distribution, whose algorithm differs between standard libraries:
    // the same frame gives the same plane everywhere (the bias of the modulo is below 1e-5 for these n).
    const Sample& s0 = grid.samples[remaining[rng() % n]];
    int neighbour[2];
    bool drawn = true;
    for (int& index : neighbour) {
      const int gu = s0.cell_u + static_cast<int>(rng() % width) - reach;
      const int gv = s0.cell_v + static_cast<int>(rng() % width) - reach;
      index = gu < 0 || gv < 0 || gu >= grid.cols || gv >= grid.rows
                  ? -1
                  : grid.at[static_cast<size_t>(gv) * grid.cols + gu];
      drawn = drawn && index >= 0 && !taken[index];
    }
    if (!drawn) continue;
    const cv::Vec3d a = grid.samples[neighbour[0]].point - s0.point, b = grid.samples[neighbour[1]].point - s0.point;
    const cv::Vec3d normal = a.cross(b);
    const double length = cv::norm(normal);
    if (!(length > 1e-6 * cv::norm(a) * cv::norm(b))) continue;  // collinear or repeated samples
    Plane plane{normal * (1.0 / length), 0, s0.point};
    plane.offset = -plane.normal.dot(s0.point);
    int count = 0;
    for (size_t j = 0; j < n; j += stride) count += within_band(plane, grid.samples[remaining[j]].point, 1.0);
    if (count > best_count) {
      best_count = count;
      *best = plane;
    }
  }
  return best_count >= 0;
}

}  // namespace

struct PlaneCandidates::Fit {
  SampleGrid grid;
  std::vector<Plane> planes;                    // largest first
  std::vector<std::vector<int>> plane_inliers;  // each plane's samples at the full band, ascending
};

double height_above(const SupportPlane& plane, const CameraIntrinsics& k, int u, int v, double z_mm) {
  return plane.normal.dot(back_project(k, u, v, z_mm)) + plane.offset_mm;
}

PlaneCandidates find_planes(const cv::Mat& depth_mm, const CameraIntrinsics& k) {
  if (depth_mm.type() != CV_32F) throw std::invalid_argument("find_planes: depth must be CV_32F millimetres");
  if (!(k.fx > 0) || !(k.fy > 0) || !std::isfinite(k.fx) || !std::isfinite(k.fy) || !std::isfinite(k.cx) ||
      !std::isfinite(k.cy))
    throw std::invalid_argument("find_planes: the focal lengths must be > 0 and the intrinsics finite");
  PlaneCandidates out;
  out.intrinsics = k;
  out.size = depth_mm.size();
  auto fit = std::make_shared<PlaneCandidates::Fit>();
  out.fit = fit;
  fit->grid = sample_grid(depth_mm, k);
  const SampleGrid& grid = fit->grid;
  const std::vector<Sample>& samples = grid.samples;
  const int total = static_cast<int>(samples.size());
  if (total < kMinSamples) return out;
  const int min_inliers = std::max(kMinSamples, static_cast<int>(std::ceil(kMinPlaneShare * total)));

  // Planes one after the other, largest first. A hypothesis is refitted on its inliers until they stop changing
  // (it came from three nearby samples, so it is tilted a little and holds only part of its surface at first),
  // then likewise within a narrower band (the wide one still holds the noise tails of what lies just above the
  // surface: a blade flat on a box top tilted the box top's plane by 2 degrees); its inliers at the full band
  // leave the pool, so that the next plane is another surface.
  std::mt19937 rng(kRansacSeed);
  std::vector<int> remaining(samples.size());
  for (int i = 0; i < total; ++i) remaining[i] = i;
  std::vector<uint8_t> taken(samples.size(), 0);
  std::vector<Plane>& planes = fit->planes;
  std::vector<std::vector<int>>& plane_inliers = fit->plane_inliers;
  while (static_cast<int>(planes.size()) < kMaxPlanes && static_cast<int>(remaining.size()) >= min_inliers) {
    Plane plane;
    if (!ransac_hypothesis(grid, remaining, taken, rng, &plane)) break;
    const bool fitted = refit_until_stable(samples, remaining, 1.0, &plane) &&
                        refit_until_stable(samples, remaining, kNarrowBand, &plane);
    if (!fitted) break;
    std::vector<int> inliers = inliers_of(plane, samples, remaining, 1.0);
    if (static_cast<int>(inliers.size()) < min_inliers) break;
    std::vector<int> rest;
    rest.reserve(remaining.size() - inliers.size());
    std::set_difference(remaining.begin(), remaining.end(), inliers.begin(), inliers.end(), std::back_inserter(rest));
    remaining.swap(rest);
    for (const int i : inliers) taken[i] = 1;
    planes.push_back(plane);
    plane_inliers.push_back(std::move(inliers));
  }
  return out;
}

SupportPlane choose_support(const PlaneCandidates& candidates, const cv::Rect* roi) {
  if (roi && (roi->width <= 0 || roi->height <= 0))
    throw std::invalid_argument("choose_support: the region of interest is empty");
  SupportPlane support;
  if (!candidates.fit) return support;
  const SampleGrid& grid = candidates.fit->grid;
  const std::vector<Sample>& samples = grid.samples;
  const std::vector<Plane>& planes = candidates.fit->planes;
  const std::vector<std::vector<int>>& plane_inliers = candidates.fit->plane_inliers;
  const int total = static_cast<int>(samples.size());
  support.candidates = static_cast<int>(planes.size());

  // No gravity direction is known in camera coordinates, so "the plane the object stands on" cannot be "the
  // lowest" or "the horizontal one". The object is near the image centre (or in the caller's roi), and what it
  // stands on surrounds it: the support is the plane that most of the plane samples nearest to that point lie on
  // (the nearest 2% of all samples). A vote of the nearest rather than a count weighted by a wide Gaussian: the
  // table and the wall around a turntable box hold several times its top's samples, farther out; with a Gaussian
  // of a quarter of the width the table wins on most such frames. A plane seen edge-on (nearly along the line of
  // sight: the side of a box, a row of samples) is never a support.
  const double centre_u = roi ? roi->x + (roi->width - 1) / 2.0 : (candidates.size.width - 1) / 2.0;
  const double centre_v = roi ? roi->y + (roi->height - 1) / 2.0 : (candidates.size.height - 1) / 2.0;
  struct Near {
    double distance2;
    int sample, plane;
  };
  std::vector<Near> near;
  near.reserve(samples.size());
  for (size_t p = 0; p < planes.size(); ++p) {
    if (!faces_camera(planes[p])) continue;
    for (const int i : plane_inliers[p]) {
      const double du = samples[i].cell_u * grid.step - centre_u, dv = samples[i].cell_v * grid.step - centre_v;
      near.push_back({du * du + dv * dv, i, static_cast<int>(p)});
    }
  }
  if (near.empty()) return support;
  const size_t voters = std::clamp<size_t>(static_cast<size_t>(kVoterShare * total), 1, near.size());
  // Ties in distance are many on a grid: the sample index makes the order total, so the vote is the same with
  // any nth_element.
  std::nth_element(near.begin(), near.begin() + (voters - 1), near.end(), [](const Near& a, const Near& b) {
    return a.distance2 != b.distance2 ? a.distance2 < b.distance2 : a.sample < b.sample;
  });
  std::vector<int> votes(planes.size(), 0);
  for (size_t j = 0; j < voters; ++j) ++votes[near[j].plane];
  size_t chosen = std::max_element(votes.begin(), votes.end()) - votes.begin();  // ties: the larger plane
  // A flat part of the object (a saw blade on the table, tilted by its handle) can make a plane of its own right
  // where the vote is; it lies on a larger plane, within kLayerMm of it where it was voted for, and that larger
  // plane is the support. Chosen, the blade's plane would lift the table beyond it by tens of millimetres.
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t p = 0; p < planes.size() && !changed; ++p) {
      if (p == chosen || plane_inliers[p].size() <= plane_inliers[chosen].size()) continue;
      if (!faces_camera(planes[p])) continue;
      double sum = 0;
      int count = 0;
      for (size_t j = 0; j < voters; ++j) {
        if (near[j].plane != static_cast<int>(chosen)) continue;
        sum += signed_distance(planes[p], samples[near[j].sample].point);
        ++count;
      }
      if (count > 0 && std::abs(sum / count) < kLayerMm) {
        chosen = p;
        changed = true;
      }
    }
  }
  support.normal = planes[chosen].normal;
  support.offset_mm = planes[chosen].offset;
  support.inliers = static_cast<int>(plane_inliers[chosen].size());
  return support;
}

SupportPlane fit_support_plane(const cv::Mat& depth_mm, const CameraIntrinsics& k, const cv::Rect* roi) {
  if (roi && (roi->width <= 0 || roi->height <= 0))
    throw std::invalid_argument("fit_support_plane: the region of interest is empty");
  return choose_support(find_planes(depth_mm, k), roi);
}

cv::Mat normalize_depth(const cv::Mat& depth, const PreprocessOptions& options, bool* table_found,
                        PlaneCandidates* planes) {
  if (depth.type() != CV_16U && depth.type() != CV_32F)
    throw std::invalid_argument("normalize_depth: depth must be CV_16U or CV_32F");
  cv::Mat mm;
  depth.convertTo(mm, CV_32F);
  if (table_found) *table_found = true;
  if (options.depth_mode == DepthMode::kTable) {
    if (!(options.table_max_height_mm > 0.f))
      throw std::invalid_argument("normalize_depth: the table height range must be > 0 mm (got " +
                                  std::to_string(options.table_max_height_mm) + ")");
    const PlaneCandidates candidates = find_planes(mm, options.intrinsics);
    if (planes) *planes = candidates;
    const SupportPlane plane = choose_support(candidates);
    const double per_mm = 255.0 / options.table_max_height_mm;
    cv::Mat out(mm.size(), CV_32F, cv::Scalar(0));
    if (!plane.found()) {
      if (table_found) *table_found = false;
      return out;
    }
    // height_above() factored as z * (column term + row term) + offset: the same sum, without two divisions per
    // pixel.
    const CameraIntrinsics& k = options.intrinsics;
    std::vector<double> column_term(mm.cols);
    for (int u = 0; u < mm.cols; ++u) column_term[u] = plane.normal[0] * ((u - k.cx) / k.fx);
    for (int v = 0; v < mm.rows; ++v) {
      const double row_term = plane.normal[1] * ((v - k.cy) / k.fy) + plane.normal[2];
      const float* in_row = mm.ptr<float>(v);
      float* out_row = out.ptr<float>(v);
      for (int u = 0; u < mm.cols; ++u) {
        if (!valid_depth(in_row[u])) continue;
        const double height = in_row[u] * (column_term[u] + row_term) + plane.offset_mm;
        out_row[u] = static_cast<float>(std::clamp(height * per_mm, 0.0, 255.0));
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
                        bool* table_found, PlaneCandidates* planes) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("make_rgbd_input: colour must be CV_8UC3");
  if (bgr.size() != depth.size()) throw std::invalid_argument("make_rgbd_input: colour and depth sizes differ");
  const cv::Mat depth_255 = normalize_depth(depth, options, table_found, planes);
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

cv::Rect zoom_window(const Box& box, int width, int height, float zoom) {
  if (!(zoom > 1.f)) return cv::Rect(0, 0, width, height);
  const float aspect = static_cast<float>(height) / width;
  const float box_w = (box[2] - box[0]) * 1.25f, box_h = (box[3] - box[1]) * 1.25f;
  const float w = std::min<float>(width, std::max({width / zoom, box_w, box_h / aspect}));
  const int win_w = std::max(1, static_cast<int>(std::lround(w)));
  const int win_h = std::max(1, std::min(height, static_cast<int>(std::lround(w * aspect))));
  const float cx = (box[0] + box[2]) / 2, cy = (box[1] + box[3]) / 2;
  const int x = std::clamp(static_cast<int>(std::lround(cx - win_w / 2.f)), 0, width - win_w);
  const int y = std::clamp(static_cast<int>(std::lround(cy - win_h / 2.f)), 0, height - win_h);
  return cv::Rect(x, y, win_w, win_h);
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

NetworkInput network_input(const cv::Mat& input, const PreprocessOptions& options) {
  NetworkInput out;
  out.scale = resize_scale(input.cols, input.rows, options);
  out.size = scaled_size(input.cols, input.rows, out.scale);
  out.image = image_to_tensor(resize_image(input, out.size));
  return out;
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
