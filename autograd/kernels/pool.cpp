#include "autograd/kernels/pool.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace affctx::kernels {

int64_t PoolGeometry::output_size(int64_t size, int kernel, int stride, int pad, bool ceil_mode) {
  const int64_t span = size + 2 * pad - kernel;
  int64_t out = (ceil_mode ? (span + stride - 1) / stride : span / stride) + 1;
  if (ceil_mode && (out - 1) * stride >= size + pad) --out;
  return out;
}

template <typename T>
void max_pool2d_forward(const PoolGeometry& g, const T* x, T* out, int64_t* argmax) {
  const int64_t plane = g.height * g.width, out_plane = g.out_h * g.out_w;
#pragma omp parallel for schedule(static)
  for (int64_t c = 0; c < g.planes; ++c) {
    const T* src = x + c * plane;
    T* dst = out + c * out_plane;
    int64_t* arg = argmax + c * out_plane;
    for (int64_t oy = 0; oy < g.out_h; ++oy) {
      const int64_t y0 = std::max<int64_t>(0, oy * g.stride_y - g.pad_y);
      const int64_t y1 = std::min<int64_t>(g.height, oy * g.stride_y - g.pad_y + g.kernel_y);
      for (int64_t ox = 0; ox < g.out_w; ++ox) {
        const int64_t x0 = std::max<int64_t>(0, ox * g.stride_x - g.pad_x);
        const int64_t x1 = std::min<int64_t>(g.width, ox * g.stride_x - g.pad_x + g.kernel_x);
        T best = -std::numeric_limits<T>::infinity();
        int64_t best_at = y0 * g.width + x0;
        for (int64_t y = y0; y < y1; ++y) {
          for (int64_t xx = x0; xx < x1; ++xx) {
            const T v = src[y * g.width + xx];
            // Strictly greater keeps the first maximum; a NaN wins and stays.
            if (v > best || (std::isnan(v) && !std::isnan(best))) {
              best = v;
              best_at = y * g.width + xx;
            }
          }
        }
        dst[oy * g.out_w + ox] = best;
        arg[oy * g.out_w + ox] = best_at;
      }
    }
  }
}

template <typename T>
void max_pool2d_backward(const PoolGeometry& g, const T* grad_out, const int64_t* argmax, T* grad_x) {
  const int64_t plane = g.height * g.width, out_plane = g.out_h * g.out_w;
  // Windows overlap only within a plane, so planes are independent.
#pragma omp parallel for schedule(static)
  for (int64_t c = 0; c < g.planes; ++c) {
    T* dst = grad_x + c * plane;
    const T* src = grad_out + c * out_plane;
    const int64_t* arg = argmax + c * out_plane;
    for (int64_t i = 0; i < out_plane; ++i) dst[arg[i]] += src[i];
  }
}

template void max_pool2d_forward<float>(const PoolGeometry&, const float*, float*, int64_t*);
template void max_pool2d_forward<double>(const PoolGeometry&, const double*, double*, int64_t*);
template void max_pool2d_backward<float>(const PoolGeometry&, const float*, const int64_t*, float*);
template void max_pool2d_backward<double>(const PoolGeometry&, const double*, const int64_t*, double*);

}  // namespace affctx::kernels
