#include "eval/wfb.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace affctx::eval {
namespace {

constexpr int32_t kNone = -1;
constexpr int kRadius = kWfbWindow / 2;

// ---- kernel: exact Euclidean distance transform with the index of the nearest foreground pixel ----

// Scratch reused across calls on the same thread: a fresh 1 MB allocation per map costs page faults that show
// up in the 56k-map benchmark.
struct EdtScratch {
  std::vector<int32_t> column_nearest_row;  // [rows * cols]
  std::vector<int32_t> next_below;          // [cols]
  std::vector<int64_t> f;                   // [cols]
  std::vector<int32_t> v;                   // [cols]
  std::vector<double> z;                    // [cols + 1]
};

// Felzenszwalb and Huttenlocher, "Distance transforms of sampled functions" (ToC 2012): exact squared Euclidean
// distances in two separable passes; carrying the argmin of each pass gives the nearest pixel itself.
// mask: rows x cols bytes, mask_step bytes per row, non-zero = foreground.
// -> sq_dist, nearest: [rows * cols] contiguous; nearest is the row-major index inside this rows x cols window.
void exact_edt_with_index(const uint8_t* mask, size_t mask_step, int rows, int cols, int32_t* sq_dist,
                          int32_t* nearest, EdtScratch& s) {
  // Pass 1, down each column: the nearest foreground row in the pixel's own column (the upper one on ties).
  s.column_nearest_row.resize(static_cast<size_t>(rows) * cols);
  int32_t* column_row = s.column_nearest_row.data();
  for (int y = 0; y < rows; ++y) {
    const uint8_t* m = mask + y * mask_step;
    int32_t* here = column_row + static_cast<size_t>(y) * cols;
    const int32_t* above = here - cols;
    for (int x = 0; x < cols; ++x) here[x] = m[x] ? y : (y > 0 ? above[x] : kNone);
  }
  s.next_below.assign(cols, kNone);
  int32_t* below = s.next_below.data();
  for (int y = rows - 1; y >= 0; --y) {
    const uint8_t* m = mask + y * mask_step;
    int32_t* here = column_row + static_cast<size_t>(y) * cols;
    for (int x = 0; x < cols; ++x) {
      if (m[x]) below[x] = y;
      if (below[x] != kNone && (here[x] == kNone || below[x] - y < y - here[x])) here[x] = below[x];
    }
  }

  // Pass 2, along each row: the lower envelope of the parabolas (x - q)^2 + f(q), f(q) = the column distance^2.
  s.f.resize(cols);
  s.v.resize(cols);
  s.z.resize(cols + 1);
  int64_t* f = s.f.data();
  int32_t* v = s.v.data();
  double* z = s.z.data();
  const double inf = std::numeric_limits<double>::infinity();
  for (int y = 0; y < rows; ++y) {
    const int32_t* row = column_row + static_cast<size_t>(y) * cols;
    int32_t* d_out = sq_dist + static_cast<size_t>(y) * cols;
    int32_t* i_out = nearest + static_cast<size_t>(y) * cols;
    int k = -1;
    for (int q = 0; q < cols; ++q) {
      if (row[q] == kNone) continue;  // a column without foreground contributes no parabola
      const int64_t dy = y - row[q];
      f[q] = dy * dy;
      if (k < 0) {
        k = 0;
        v[0] = q;
        z[0] = -inf;
        z[1] = inf;
        continue;
      }
      // Where parabola q overtakes the envelope's last parabola; the inputs are integers below ~1e6, so the
      // double quotient orders exactly against the integer x and the other crossings. z[0] = -inf stops at k = 0.
      auto crossing = [&](int64_t p) {
        return static_cast<double>((f[q] + int64_t{q} * q) - (f[p] + p * p)) / static_cast<double>(2 * (q - p));
      };
      double cross = crossing(v[k]);
      while (cross <= z[k]) {
        --k;
        cross = crossing(v[k]);
      }
      ++k;
      v[k] = q;
      z[k] = cross;
      z[k + 1] = inf;
    }
    if (k < 0) {  // no foreground anywhere in the mask
      std::fill(d_out, d_out + cols, kNone);
      std::fill(i_out, i_out + cols, kNone);
      continue;
    }
    int j = 0;
    for (int x = 0; x < cols; ++x) {
      while (z[j + 1] < x) ++j;
      const int64_t dx = x - v[j];
      d_out[x] = static_cast<int32_t>(dx * dx + f[v[j]]);
      i_out[x] = row[v[j]] * cols + v[j];
    }
  }
}

// ---- the metric ----

// B = 2 - exp(α·Dst) outside the GT depends only on the integer squared distance d²: tabulate 2 - exp(α·√d²)
// for every d² an image up to 724x724 can have (the same expression, so the same bits, as computing it inline).
constexpr int32_t kFalsePositiveTableSize = 1 << 20;
const double* false_positive_weight_table() {
  static const std::vector<double> table = [] {
    const double alpha = std::log(0.5) / 5.0;
    std::vector<double> t(kFalsePositiveTableSize);
    for (int32_t sq = 0; sq < kFalsePositiveTableSize; ++sq) t[sq] = 2.0 - std::exp(alpha * std::sqrt(double(sq)));
    return t;
  }();
  return table.data();
}

struct Box {  // inclusive pixel bounds; empty while y0 > y1
  int y0 = std::numeric_limits<int>::max(), y1 = -1, x0 = std::numeric_limits<int>::max(), x1 = -1;
  bool empty() const { return y0 > y1; }
  void add(int y, int x) {
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
  }
  void add(const Box& b) {
    if (b.empty()) return;
    add(b.y0, b.x0);
    add(b.y1, b.x1);
  }
  Box grown(int r, int rows, int cols) const {
    return {std::max(0, y0 - r), std::min(rows - 1, y1 + r), std::max(0, x0 - r), std::min(cols - 1, x1 + r)};
  }
  int height() const { return y1 - y0 + 1; }
  int width() const { return x1 - x0 + 1; }
};

struct WfbScratch {
  EdtScratch edt;
  std::vector<int32_t> sq_dist, nearest;  // over the working window
  std::vector<double> et;                 // over the GT box grown by the Gaussian radius
  std::vector<double> et_rows;            // Et correlated along rows, over the grown box's rows x GT columns
};

// The 7 taps of the 1D Gaussian whose outer product is fspecial('gaussian', 7, 5): separable, so EA costs 14
// multiply-adds a pixel instead of 49.
const double* wfb_gaussian_taps() {
  static const std::array<double, kWfbWindow> taps = [] {
    std::array<double, kWfbWindow> t{};
    double sum = 0.0;
    for (int i = 0; i < kWfbWindow; ++i) {
      const double d = i - kRadius;
      t[i] = std::exp(-d * d / (2.0 * kWfbSigma * kWfbSigma));
      sum += t[i];
    }
    for (double& v : t) v /= sum;
    return t;
  }();
  return taps.data();
}

template <typename T>
double unit_value(T raw) {
  if constexpr (std::is_same_v<T, uint8_t>) {
    return raw ? 1.0 : 0.0;
  } else {
    return static_cast<double>(raw);
  }
}

// What one scan of the two maps finds: the GT's bounds and size, and the bounds of the pixels whose error
// E = |FG - GT| is non-zero.
struct MapBounds {
  Box gt_box, error_box;
  int64_t gt_count = 0;
};

// One scan: check the values, find the GT, and bound the pixels whose error is non-zero.
template <typename T>
MapBounds scan_maps(const cv::Mat& fg, const cv::Mat& gt) {
  const int rows = gt.rows, cols = gt.cols;
  MapBounds bounds;
  Box& gt_box = bounds.gt_box;
  Box& error_box = bounds.error_box;
  int64_t& gt_count = bounds.gt_count;
  for (int y = 0; y < rows; ++y) {
    const T* f = fg.ptr<T>(y);
    const uint8_t* g = gt.ptr<uint8_t>(y);
    int gt_first = -1, gt_last = -1, error_first = -1, error_last = -1;
    auto visit = [&](int x) {
      const double value = unit_value(f[x]);
      if constexpr (!std::is_same_v<T, uint8_t>) {
        if (!(value >= 0.0 && value <= 1.0)) {
          std::ostringstream msg;
          msg << "weighted_fmeasure: foreground map value " << value << " at row " << y << ", column " << x
              << " is outside [0, 1]";
          throw std::invalid_argument(msg.str());
        }
      }
      const bool is_gt = g[x] != 0;
      if (is_gt) {
        ++gt_count;
        if (gt_first < 0) gt_first = x;
        gt_last = x;
      }
      if (value != (is_gt ? 1.0 : 0.0)) {
        if (error_first < 0) error_first = x;
        error_last = x;
      }
    };
    if constexpr (std::is_same_v<T, uint8_t>) {
      // Masks are mostly background in both maps: skip eight such pixels at a time.
      int x = 0;
      while (x < cols) {
        if (x + 8 <= cols) {
          uint64_t fw, gw;
          std::memcpy(&fw, f + x, 8);
          std::memcpy(&gw, g + x, 8);
          if ((fw | gw) == 0) {
            x += 8;
            continue;
          }
        }
        visit(x++);
      }
    } else {
      for (int x = 0; x < cols; ++x) visit(x);
    }
    if (gt_first >= 0) {
      gt_box.add(y, gt_first);
      gt_box.add(y, gt_last);
    }
    if (error_first >= 0) {
      error_box.add(y, error_first);
      error_box.add(y, error_last);
    }
  }
  return bounds;
}

// Et = the error of the nearest GT pixel (a GT pixel is its own nearest), where E there is 1 - FG.
// s.nearest: [window] -> s.et: [grown.height(), grown.width()]
template <typename T>
void nearest_gt_error(const cv::Mat& fg, const Box& window, const Box& grown, WfbScratch& s) {
  const int ww = window.width();
  auto fg_at = [&](int y, int x) { return unit_value(fg.ptr<T>(y)[x]); };
  const int gh = grown.height(), gw = grown.width();
  s.et.resize(static_cast<size_t>(gh) * gw);
  for (int y = grown.y0; y <= grown.y1; ++y) {
    const int32_t* near = s.nearest.data() + static_cast<size_t>(y - window.y0) * ww;
    double* et = s.et.data() + static_cast<size_t>(y - grown.y0) * gw;
    for (int x = grown.x0; x <= grown.x1; ++x) {
      const int32_t q = near[x - window.x0];
      et[x - grown.x0] = 1.0 - fg_at(window.y0 + q / ww, window.x0 + q % ww);
    }
  }
}

// EA's first, row-wise half: Et correlated along rows with the Gaussian taps, zero padding outside the image's
// `cols` columns; only the GT's columns are needed.
// s.et: [gh, gw] -> s.et_rows: [gh, gt_box.width()]
void correlate_rows(const double* taps, const Box& grown, const Box& gt_box, int cols, WfbScratch& s) {
  const int gh = grown.height(), gw = grown.width();
  const int gt_w = gt_box.width();
  s.et_rows.resize(static_cast<size_t>(gh) * gt_w);
  for (int r = 0; r < gh; ++r) {
    const double* et = s.et.data() + static_cast<size_t>(r) * gw;
    double* out = s.et_rows.data() + static_cast<size_t>(r) * gt_w;
    for (int x = gt_box.x0; x <= gt_box.x1; ++x) {
      double acc = 0.0;
      for (int d = -kRadius; d <= kRadius; ++d) {
        const int xx = x + d;
        if (xx >= 0 && xx < cols) acc += taps[d + kRadius] * et[xx - grown.x0];
      }
      out[x - gt_box.x0] = acc;
    }
  }
}

// Σ_GT Ew with Ew = min(E, EA) on the GT: EA's second, column-wise half on the fly, down s.et_rows.
template <typename T>
double weighted_error_on_gt(const cv::Mat& fg, const cv::Mat& gt, const double* taps, const Box& grown,
                            const Box& gt_box, const WfbScratch& s) {
  const int rows = gt.rows;
  const int gt_w = gt_box.width();
  double ew_on_gt = 0.0;
  for (int y = gt_box.y0; y <= gt_box.y1; ++y) {
    const T* f = fg.ptr<T>(y);
    const uint8_t* g = gt.ptr<uint8_t>(y);
    for (int x = gt_box.x0; x <= gt_box.x1; ++x) {
      if (!g[x]) continue;
      const double error = 1.0 - unit_value(f[x]);
      double ea = 0.0;
      for (int d = -kRadius; d <= kRadius; ++d) {
        const int yy = y + d;
        if (yy >= 0 && yy < rows) {
          ea += taps[d + kRadius] * s.et_rows[static_cast<size_t>(yy - grown.y0) * gt_w + (x - gt_box.x0)];
        }
      }
      ew_on_gt += ea < error ? ea : error;
    }
  }
  return ew_on_gt;
}

// FPw = Σ_¬GT Ew with Ew = E * B outside the GT, B = 2 - exp(α·Dst), over the window, without branches (a GT
// or zero pixel adds +0): four partial sums so that the additions do not wait on each other. The window's
// largest d² is (height-1)² + (width-1)²: inside the table or not.
template <typename T>
double weighted_false_positives(const cv::Mat& fg, const cv::Mat& gt, const Box& window, const WfbScratch& s) {
  const int wh = window.height(), ww = window.width();
  const double alpha = std::log(0.5) / 5.0;
  const double* b_table = false_positive_weight_table();
  double fp_partial[4] = {0.0, 0.0, 0.0, 0.0};
  const bool tabulated = int64_t{wh - 1} * (wh - 1) + int64_t{ww - 1} * (ww - 1) < kFalsePositiveTableSize;
  for (int y = window.y0; y <= window.y1; ++y) {
    const T* f = fg.ptr<T>(y) + window.x0;
    const uint8_t* g = gt.ptr<uint8_t>(y) + window.x0;
    const int32_t* sq = s.sq_dist.data() + static_cast<size_t>(y - window.y0) * ww;
    for (int x = 0; x < ww; ++x) {
      const double value = g[x] ? 0.0 : unit_value(f[x]);
      const double b = tabulated ? b_table[sq[x]] : 2.0 - std::exp(alpha * std::sqrt(static_cast<double>(sq[x])));
      fp_partial[x & 3] += value * b;
    }
  }
  return (fp_partial[0] + fp_partial[1]) + (fp_partial[2] + fp_partial[3]);
}

template <typename T>
std::optional<double> weighted_fmeasure_typed(const cv::Mat& fg, const cv::Mat& gt) {
  const int rows = gt.rows, cols = gt.cols;
  const MapBounds bounds = scan_maps<T>(fg, gt);
  if (bounds.gt_count == 0) return std::nullopt;
  const Box& gt_box = bounds.gt_box;

  // Working window: the Gaussian reads Et up to kRadius around the GT, and Ew is zero wherever E is zero outside
  // the GT, so sums over this window equal the reference's sums over the whole image.
  const Box grown = gt_box.grown(kRadius, rows, cols);
  Box window = grown;
  window.add(bounds.error_box);
  const int wh = window.height(), ww = window.width();

  thread_local WfbScratch s;
  s.sq_dist.resize(static_cast<size_t>(wh) * ww);
  s.nearest.resize(static_cast<size_t>(wh) * ww);
  exact_edt_with_index(gt.ptr<uint8_t>(window.y0) + window.x0, gt.step[0], wh, ww, s.sq_dist.data(),
                       s.nearest.data(), s.edt);
  nearest_gt_error<T>(fg, window, grown, s);

  // EA = Et correlated with the separable 7x7 Gaussian, zero padding; only needed on GT pixels. Ew = min(E, EA)
  // on the GT, E * B outside.
  const double* taps = wfb_gaussian_taps();
  correlate_rows(taps, grown, gt_box, cols, s);
  const double ew_on_gt = weighted_error_on_gt<T>(fg, gt, taps, grown, gt_box, s);
  const double fp_weighted = weighted_false_positives<T>(fg, gt, window, s);

  const double gt_sum = static_cast<double>(bounds.gt_count);
  const double tp_weighted = gt_sum - ew_on_gt;
  const double recall = 1.0 - ew_on_gt / gt_sum;
  const double precision = tp_weighted / (kWfbEps + tp_weighted + fp_weighted);
  const double beta2 = kWfbBeta * kWfbBeta;
  return (1.0 + beta2) * recall * precision / (kWfbEps + recall + beta2 * precision);
}

}  // namespace

NearestForeground nearest_foreground(const cv::Mat& mask) {
  if (mask.type() != CV_8UC1) throw std::invalid_argument("nearest_foreground: the mask must be CV_8UC1");
  NearestForeground out{cv::Mat(mask.size(), CV_32SC1), cv::Mat(mask.size(), CV_32SC1)};
  if (mask.empty()) return out;
  EdtScratch scratch;
  exact_edt_with_index(mask.ptr<uint8_t>(0), mask.step[0], mask.rows, mask.cols,
                       out.squared_distance.ptr<int32_t>(0), out.nearest.ptr<int32_t>(0), scratch);
  return out;
}

std::optional<double> weighted_fmeasure(const cv::Mat& foreground, const cv::Mat& ground_truth) {
  if (ground_truth.type() != CV_8UC1) {
    throw std::invalid_argument("weighted_fmeasure: the ground truth must be a CV_8UC1 mask");
  }
  if (foreground.size() != ground_truth.size()) {
    std::ostringstream msg;
    msg << "weighted_fmeasure: foreground map is " << foreground.cols << "x" << foreground.rows
        << " but the ground truth is " << ground_truth.cols << "x" << ground_truth.rows;
    throw std::invalid_argument(msg.str());
  }
  if (ground_truth.empty()) return std::nullopt;
  switch (foreground.type()) {
    case CV_8UC1: return weighted_fmeasure_typed<uint8_t>(foreground, ground_truth);
    case CV_32FC1: return weighted_fmeasure_typed<float>(foreground, ground_truth);
    case CV_64FC1: return weighted_fmeasure_typed<double>(foreground, ground_truth);
    default:
      throw std::invalid_argument("weighted_fmeasure: the foreground map must be CV_8UC1 (mask), CV_32FC1 or "
                                  "CV_64FC1 (values in [0, 1])");
  }
}

}  // namespace affctx::eval
