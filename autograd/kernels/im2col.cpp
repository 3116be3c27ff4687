#include "autograd/kernels/im2col.h"

#include <algorithm>
#include <cstring>

namespace affctx::kernels {
namespace {

// The output columns [first, last) whose tap at input offset `offset` (= k*dilation - pad) lands inside
// [0, size): offset + o*stride in [0, size).
inline void valid_range(int64_t offset, int stride, int64_t size, int64_t count, int64_t& first, int64_t& last) {
  first = offset >= 0 ? 0 : (-offset + stride - 1) / stride;
  last = size - offset <= 0 ? 0 : (size - offset + stride - 1) / stride;
  first = std::min(first, count);
  last = std::clamp(last, first, count);
}

// Visits the tile [p_begin, p_end) one output row segment at a time, calling
// visit(row_offset_in_tile, oy, ox_begin, ox_end) for each; segments keep the inner loops branch-free.
template <typename Visit>
inline void for_each_segment(const Im2colGeometry& g, int64_t p_begin, int64_t p_end, Visit&& visit) {
  int64_t p = p_begin;
  while (p < p_end) {
    const int64_t oy = p / g.out_w;
    const int64_t ox0 = p - oy * g.out_w;
    const int64_t ox1 = std::min(g.out_w, ox0 + (p_end - p));
    visit(p - p_begin, oy, ox0, ox1);
    p += ox1 - ox0;
  }
}

}  // namespace

template <typename T>
void im2col(const Im2colGeometry& g, const T* image, int64_t p_begin, int64_t p_end, T* cols) {
  const int64_t tile = p_end - p_begin;
  const int64_t plane = g.height * g.width;
  for (int64_t c = 0; c < g.channels; ++c) {
    const T* src_plane = image + c * plane;
    for (int64_t ky = 0; ky < g.kernel_h; ++ky) {
      const int64_t off_y = ky * g.dilation_y - g.pad_y;
      for (int64_t kx = 0; kx < g.kernel_w; ++kx) {
        const int64_t off_x = kx * g.dilation_x - g.pad_x;
        int64_t valid0, valid1;
        valid_range(off_x, g.stride_x, g.width, g.out_w, valid0, valid1);
        T* dst_row = cols + ((c * g.kernel_h + ky) * g.kernel_w + kx) * tile;
        for_each_segment(g, p_begin, p_end, [&](int64_t at, int64_t oy, int64_t ox0, int64_t ox1) {
          T* dst = dst_row + at;  // dst[ox - ox0] is position (oy, ox)
          const int64_t iy = oy * g.stride_y + off_y;
          if (iy < 0 || iy >= g.height) {
            std::fill(dst, dst + (ox1 - ox0), T(0));
            return;
          }
          const int64_t a = std::clamp(valid0, ox0, ox1), b = std::clamp(valid1, a, ox1);
          std::fill(dst, dst + (a - ox0), T(0));
          const T* row = src_plane + iy * g.width;  // row[off_x + ox * stride_x] is the tap of (oy, ox)
          if (g.stride_x == 1) {
            if (b > a) std::memcpy(dst + (a - ox0), row + off_x + a, sizeof(T) * (b - a));
          } else {
            for (int64_t ox = a; ox < b; ++ox) dst[ox - ox0] = row[off_x + ox * g.stride_x];
          }
          std::fill(dst + (b - ox0), dst + (ox1 - ox0), T(0));
        });
      }
    }
  }
}

template <typename T>
void col2im_add(const Im2colGeometry& g, const T* cols, int64_t p_begin, int64_t p_end, T* image) {
  const int64_t tile = p_end - p_begin;
  const int64_t plane = g.height * g.width;
  for (int64_t c = 0; c < g.channels; ++c) {
    T* dst_plane = image + c * plane;
    for (int64_t ky = 0; ky < g.kernel_h; ++ky) {
      const int64_t off_y = ky * g.dilation_y - g.pad_y;
      for (int64_t kx = 0; kx < g.kernel_w; ++kx) {
        const int64_t off_x = kx * g.dilation_x - g.pad_x;
        int64_t valid0, valid1;
        valid_range(off_x, g.stride_x, g.width, g.out_w, valid0, valid1);
        const T* src_row = cols + ((c * g.kernel_h + ky) * g.kernel_w + kx) * tile;
        for_each_segment(g, p_begin, p_end, [&](int64_t at, int64_t oy, int64_t ox0, int64_t ox1) {
          const int64_t iy = oy * g.stride_y + off_y;
          if (iy < 0 || iy >= g.height) return;
          const T* src = src_row + at;  // src[ox - ox0] is position (oy, ox)
          const int64_t a = std::clamp(valid0, ox0, ox1), b = std::clamp(valid1, a, ox1);
          T* row = dst_plane + iy * g.width;
          for (int64_t ox = a; ox < b; ++ox) row[off_x + ox * g.stride_x] += src[ox - ox0];
        });
      }
    }
  }
}

template void im2col<float>(const Im2colGeometry&, const float*, int64_t, int64_t, float*);
template void im2col<double>(const Im2colGeometry&, const double*, int64_t, int64_t, double*);
template void col2im_add<float>(const Im2colGeometry&, const float*, int64_t, int64_t, float*);
template void col2im_add<double>(const Im2colGeometry&, const double*, int64_t, int64_t, double*);

}  // namespace affctx::kernels
