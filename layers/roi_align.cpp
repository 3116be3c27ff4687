#include "layers/roi_align.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "autograd/shape.h"

namespace affctx {

namespace {

// One bilinear sample: four feature-plane offsets and their weights (all weights 0 for a sample off the map).
template <typename T>
struct BilinearTap {
  int64_t offset[4];
  T weight[4];
};

// Detectron2's bilinear_interpolate, as a tap list so forward and backward share it.
template <typename T>
BilinearTap<T> bilinear_tap(int height, int width, T y, T x) {
  BilinearTap<T> tap{{0, 0, 0, 0}, {0, 0, 0, 0}};
  if (y < T(-1) || y > T(height) || x < T(-1) || x > T(width)) return tap;
  y = std::max(y, T(0));
  x = std::max(x, T(0));
  int y_low = static_cast<int>(y), x_low = static_cast<int>(x);
  int y_high, x_high;
  if (y_low >= height - 1) {
    y_high = y_low = height - 1;
    y = static_cast<T>(y_low);
  } else {
    y_high = y_low + 1;
  }
  if (x_low >= width - 1) {
    x_high = x_low = width - 1;
    x = static_cast<T>(x_low);
  } else {
    x_high = x_low + 1;
  }
  const T ly = y - y_low, lx = x - x_low, hy = T(1) - ly, hx = T(1) - lx;
  tap.offset[0] = static_cast<int64_t>(y_low) * width + x_low;
  tap.offset[1] = static_cast<int64_t>(y_low) * width + x_high;
  tap.offset[2] = static_cast<int64_t>(y_high) * width + x_low;
  tap.offset[3] = static_cast<int64_t>(y_high) * width + x_high;
  tap.weight[0] = hy * hx;
  tap.weight[1] = hy * lx;
  tap.weight[2] = ly * hx;
  tap.weight[3] = ly * lx;
  return tap;
}

// The taps of one RoI, bin by bin ([PH * PW] bins, `per_bin` taps each), with the 1/count averaging folded into
// the weights. The same for every channel, so it is computed once per RoI.
template <typename T>
std::vector<BilinearTap<T>> roi_taps(const T* roi, int height, int width, const RoIAlignOptions& o, int& per_bin) {
  const T scale = static_cast<T>(o.spatial_scale);
  const T offset = o.aligned ? T(0.5) : T(0);
  const T start_x = roi[0] * scale - offset, start_y = roi[1] * scale - offset;
  T roi_w = roi[2] * scale - offset - start_x, roi_h = roi[3] * scale - offset - start_y;
  if (!o.aligned) {
    roi_w = std::max(roi_w, T(1));
    roi_h = std::max(roi_h, T(1));
  }
  const T bin_h = roi_h / o.pooled_height, bin_w = roi_w / o.pooled_width;
  const auto adaptive = [](T size, int bins) { return std::max(1, static_cast<int>(std::ceil(size / bins))); };
  const int grid_h = o.sampling_ratio > 0 ? o.sampling_ratio : adaptive(roi_h, o.pooled_height);
  const int grid_w = o.sampling_ratio > 0 ? o.sampling_ratio : adaptive(roi_w, o.pooled_width);
  per_bin = grid_h * grid_w;
  const T inv_count = T(1) / static_cast<T>(per_bin);
  std::vector<BilinearTap<T>> taps;
  taps.reserve(static_cast<size_t>(o.pooled_height) * o.pooled_width * per_bin);
  for (int ph = 0; ph < o.pooled_height; ++ph)
    for (int pw = 0; pw < o.pooled_width; ++pw)
      for (int iy = 0; iy < grid_h; ++iy) {
        const T y = start_y + ph * bin_h + (iy + T(0.5)) * bin_h / grid_h;
        for (int ix = 0; ix < grid_w; ++ix) {
          const T x = start_x + pw * bin_w + (ix + T(0.5)) * bin_w / grid_w;
          BilinearTap<T> tap = bilinear_tap(height, width, y, x);
          for (T& w : tap.weight) w *= inv_count;
          taps.push_back(tap);
        }
      }
  return taps;
}

void check_options(const RoIAlignOptions& o) {
  check_shape(o.pooled_height > 0 && o.pooled_width > 0 && o.sampling_ratio >= 0 && o.spatial_scale > 0,
              "roi_align", "pooled size and spatial_scale must be positive, sampling_ratio >= 0");
}

}  // namespace

template <typename T>
void roi_align_forward_kernel(const T* features, int channels, int height, int width, const T* rois, int num_rois,
                              const RoIAlignOptions& options, T* out) {
  const int64_t bins = static_cast<int64_t>(options.pooled_height) * options.pooled_width;
  const int64_t plane = static_cast<int64_t>(height) * width;
#pragma omp parallel for schedule(dynamic)
  for (int r = 0; r < num_rois; ++r) {
    int per_bin = 0;
    const std::vector<BilinearTap<T>> taps = roi_taps(rois + 4 * r, height, width, options, per_bin);
    for (int c = 0; c < channels; ++c) {
      const T* f = features + c * plane;
      T* o = out + (static_cast<int64_t>(r) * channels + c) * bins;
      for (int64_t b = 0; b < bins; ++b) {
        T sum = 0;
        for (int s = 0; s < per_bin; ++s) {
          const BilinearTap<T>& t = taps[b * per_bin + s];
          sum += t.weight[0] * f[t.offset[0]] + t.weight[1] * f[t.offset[1]] + t.weight[2] * f[t.offset[2]] +
                 t.weight[3] * f[t.offset[3]];
        }
        o[b] = sum;
      }
    }
  }
}

template <typename T>
void roi_align_backward_kernel(const T* grad_out, int channels, int height, int width, const T* rois, int num_rois,
                               const RoIAlignOptions& options, T* grad_features) {
  const int64_t bins = static_cast<int64_t>(options.pooled_height) * options.pooled_width;
  const int64_t plane = static_cast<int64_t>(height) * width;
  // The taps of every RoI up front (R * bins * samples entries), so one parallel region covers all RoIs.
  std::vector<std::vector<BilinearTap<T>>> taps(num_rois);
  std::vector<int> per_bin(num_rois, 0);
  for (int r = 0; r < num_rois; ++r) taps[r] = roi_taps(rois + 4 * r, height, width, options, per_bin[r]);
  // Bins of one RoI and of different RoIs scatter into the same pixels, so threads split the channels: each
  // channel's gradient plane is written by one thread only.
#pragma omp parallel for schedule(static)
  for (int c = 0; c < channels; ++c) {
    T* gf = grad_features + c * plane;
    std::fill(gf, gf + plane, T(0));
    for (int r = 0; r < num_rois; ++r) {
      const T* go = grad_out + (static_cast<int64_t>(r) * channels + c) * bins;
      const int n = per_bin[r];
      for (int64_t b = 0; b < bins; ++b) {
        const T g = go[b];
        if (g == T(0)) continue;
        for (int s = 0; s < n; ++s) {
          const BilinearTap<T>& t = taps[r][b * n + s];
          for (int k = 0; k < 4; ++k) gf[t.offset[k]] += g * t.weight[k];
        }
      }
    }
  }
}

template <typename T>
VariableT<T> roi_align(const VariableT<T>& features, const TensorT<T>& rois, const RoIAlignOptions& options) {
  check_options(options);
  const Shape& fs = features.shape();
  check_shape(fs.size() == 4 && fs[0] == 1, "roi_align",
              "features " + shape_str(fs) + " must be [1, C, H, W] (one image)");
  check_shape(rois.dim() == 2 && rois.size(1) == 4, "roi_align", "rois " + shape_str(rois.shape()) + " must be [R, 4]");
  const int c = static_cast<int>(fs[1]), h = static_cast<int>(fs[2]), w = static_cast<int>(fs[3]);
  const int r = static_cast<int>(rois.size(0));
  // features: [1, C, H, W], rois: [R, 4] -> out: [R, C, PH, PW]
  TensorT<T> out({rois.size(0), fs[1], options.pooled_height, options.pooled_width});
  roi_align_forward_kernel(features.value().data(), c, h, w, rois.data(), r, options, out.data());
  // Backward needs only the boxes and the sizes, never the features.
  return make_result<T>(
      out, {features},
      [rois, options, fs, c, h, w, r](const TensorT<T>& grad_out, GradSink<T>& sink) {
        if (!sink.needs(0)) return;
        TensorT<T> grad_features(fs);
        roi_align_backward_kernel(grad_out.data(), c, h, w, rois.data(), r, options, grad_features.data());
        sink.add(0, grad_features);
      },
      "roi_align");
}

template <typename T>
VariableT<T> roi_align(const VariableT<T>& features, const std::vector<Box>& rois, const RoIAlignOptions& options) {
  TensorT<T> boxes({static_cast<int64_t>(rois.size()), 4});
  for (size_t i = 0; i < rois.size(); ++i)
    for (int k = 0; k < 4; ++k) boxes[static_cast<int64_t>(i) * 4 + k] = static_cast<T>(rois[i][k]);
  return roi_align(features, boxes, options);
}

#define AFFCTX_INSTANTIATE_ROI_ALIGN(T)                                                                          \
  template VariableT<T> roi_align<T>(const VariableT<T>&, const std::vector<Box>&, const RoIAlignOptions&);    \
  template VariableT<T> roi_align<T>(const VariableT<T>&, const TensorT<T>&, const RoIAlignOptions&);          \
  template void roi_align_forward_kernel<T>(const T*, int, int, int, const T*, int, const RoIAlignOptions&, T*); \
  template void roi_align_backward_kernel<T>(const T*, int, int, int, const T*, int, const RoIAlignOptions&, T*);
AFFCTX_INSTANTIATE_ROI_ALIGN(float)
AFFCTX_INSTANTIATE_ROI_ALIGN(double)
#undef AFFCTX_INSTANTIATE_ROI_ALIGN

}  // namespace affctx
