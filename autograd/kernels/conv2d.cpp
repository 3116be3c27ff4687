#include "autograd/kernels/conv2d.h"

#include <omp.h>

#include <algorithm>
#include <vector>

#include "autograd/kernels/conv2d_direct.h"
#include "autograd/kernels/gemm.h"
#include "autograd/kernels/im2col.h"

namespace affctx::kernels {
namespace {

// Each thread unfolds at most this much of the image at a time (per scratch buffer): large enough for the GEMM
// to run at full speed, small enough to stay in L2/L3 next to the weights.
constexpr int64_t kScratchBytes = int64_t(2) << 20;
// A tile narrower than this starves the GEMM; it wins over the byte budget for huge kernels. The weight
// gradient sums over tiles, re-reading and re-writing all of grad_weight per tile, so it needs wider tiles.
constexpr int64_t kMinTile = 64;
constexpr int64_t kMinWeightGradTile = 256;

int64_t ceil_div(int64_t a, int64_t b) { return (a + b - 1) / b; }

// Splits `positions` into equal tiles of at most the scratch budget for `rows` unfolded rows, with enough tiles
// that `outer` independent jobs times the tiles keep every thread busy.
int64_t tile_size(int64_t rows, int64_t positions, int64_t outer, size_t elem_bytes, int64_t min_tile) {
  const int64_t threads = omp_get_max_threads();
  const int64_t budget = std::max<int64_t>(min_tile, kScratchBytes / std::max<int64_t>(1, rows * elem_bytes));
  int64_t tiles = ceil_div(positions, budget);
  if (outer * tiles < 4 * threads) tiles = ceil_div(ceil_div(outer * tiles, threads) * threads, outer);
  tiles = std::clamp<int64_t>(tiles, 1, std::max<int64_t>(1, positions));
  return ceil_div(positions, tiles);
}

// The unfolding of `channels` input channels of one image group.
Im2colGeometry unfold_geometry(const ConvGeometry& g, int64_t channels) {
  Im2colGeometry u;
  u.channels = channels;
  u.height = g.height;
  u.width = g.width;
  u.kernel_h = g.kernel_h;
  u.kernel_w = g.kernel_w;
  u.stride_y = g.stride_y;
  u.stride_x = g.stride_x;
  u.pad_y = g.pad_y;
  u.pad_x = g.pad_x;
  u.dilation_y = g.dilation_y;
  u.dilation_x = g.dilation_x;
  u.out_h = g.out_h;
  u.out_w = g.out_w;
  return u;
}

// Scratch buffer `slot` of the calling thread, at least `count` long, kept for the thread's lifetime (OpenMP
// keeps its threads): allocating megabytes per call would have the kernel fault the pages in again every time.
// Slots: 0 unfolded patches, 1 their gradient, 2 a flipped weight (held by the caller of a parallel region).
template <typename T>
T* thread_scratch(int slot, int64_t count) {
  thread_local std::vector<T> buffers[3];
  std::vector<T>& buffer = buffers[slot];
  if (static_cast<int64_t>(buffer.size()) < count) buffer.resize(count);
  return buffer.data();
}

// weight: [c_out, c_in/groups, KH, KW] -> flipped: [c_in, c_out/groups, KH, KW], each kernel rotated by 180
// degrees: the weight of the convolution that maps grad_out back onto the input when the stride is 1.
template <typename T>
void flip_weight(const ConvGeometry& g, const T* weight, T* flipped) {
  const int64_t cin_g = g.c_in / g.groups, cout_g = g.c_out / g.groups, taps = g.kernel_h * g.kernel_w;
  for (int64_t grp = 0; grp < g.groups; ++grp)
    for (int64_t co = 0; co < cout_g; ++co)
      for (int64_t ci = 0; ci < cin_g; ++ci) {
        const T* src = weight + ((grp * cout_g + co) * cin_g + ci) * taps;
        T* dst = flipped + ((grp * cin_g + ci) * cout_g + co) * taps;
        for (int64_t t = 0; t < taps; ++t) dst[t] = src[taps - 1 - t];
      }
}

// With stride 1, the input gradient is itself a convolution of grad_out ("full" padding d (k - 1) - p, flipped
// kernel): unfolding with im2col and one GEMM beats a GEMM followed by col2im's scatter-adds.
bool input_grad_is_a_convolution(const ConvGeometry& g) {
  return g.stride_y == 1 && g.stride_x == 1 && !g.pointwise() &&
         g.dilation_y * (g.kernel_h - 1) >= g.pad_y && g.dilation_x * (g.kernel_w - 1) >= g.pad_x;
}

ConvGeometry input_grad_geometry(const ConvGeometry& g) {
  ConvGeometry f = g;
  f.c_in = g.c_out, f.height = g.out_h, f.width = g.out_w;
  f.c_out = g.c_in, f.out_h = g.height, f.out_w = g.width;
  f.pad_y = g.dilation_y * int(g.kernel_h - 1) - g.pad_y;
  f.pad_x = g.dilation_x * int(g.kernel_w - 1) - g.pad_x;
  return f;
}

}  // namespace

int64_t ConvGeometry::output_size(int64_t size, int64_t kernel, int stride, int pad, int dilation) {
  return (size + 2 * pad - dilation * (kernel - 1) - 1) / stride + 1;
}

bool ConvGeometry::pointwise() const {
  return kernel_h == 1 && kernel_w == 1 && stride_y == 1 && stride_x == 1 && pad_y == 0 && pad_x == 0;
}

template <typename T>
void conv2d_forward(const ConvGeometry& g, const T* x, const T* weight, const T* bias, T* out) {
  if (conv2d_direct_applies(g)) return conv2d_direct_forward(g, x, weight, bias, out);
  const int64_t cin_g = g.c_in / g.groups, cout_g = g.c_out / g.groups;
  const int64_t plane = g.height * g.width, positions = g.out_h * g.out_w;
  const int64_t rows = cin_g * g.kernel_h * g.kernel_w;  // K of the GEMM
  const bool pointwise = g.pointwise();
  const int64_t images = g.batch * g.groups;
  const int64_t tile = tile_size(pointwise ? 1 : rows, positions, images, sizeof(T), kMinTile);
  const int64_t tiles = ceil_div(positions, tile);
  const Im2colGeometry unfold = unfold_geometry(g, cin_g);
  if (images == 0 || positions == 0 || cout_g == 0) return;

#pragma omp parallel
  {
    T* cols = pointwise ? nullptr : thread_scratch<T>(0, rows * tile);
#pragma omp for schedule(dynamic, 1)
    for (int64_t job = 0; job < images * tiles; ++job) {
      const int64_t n = job / (g.groups * tiles), grp = job / tiles % g.groups, t = job % tiles;
      const int64_t p0 = t * tile, p1 = std::min(positions, p0 + tile);
      const T* x_ng = x + (n * g.c_in + grp * cin_g) * plane;  // [cin_g, H, W]
      T* out_ng = out + (n * g.c_out + grp * cout_g) * positions;  // [cout_g, OH*OW]
      // patches: [rows, p1 - p0] with row stride ld
      const T* patches = x_ng + p0;
      int64_t ld = plane;
      if (!pointwise) {
        im2col(unfold, x_ng, p0, p1, cols);
        patches = cols;
        ld = p1 - p0;
      }
      // out_ng[:, p0:p1] = weight_g [cout_g, rows] * patches
      gemm<T>(false, false, cout_g, p1 - p0, rows, T(1), weight + grp * cout_g * rows, rows, patches, ld, T(0),
              out_ng + p0, positions);
      if (bias) {
        for (int64_t co = 0; co < cout_g; ++co) {
          const T b = bias[grp * cout_g + co];
          T* row = out_ng + co * positions;
          for (int64_t p = p0; p < p1; ++p) row[p] += b;
        }
      }
    }
  }
}

template <typename T>
void conv2d_backward(const ConvGeometry& g, const T* x, const T* weight, const T* grad_out, T* grad_x,
                     T* grad_weight) {
  if (!grad_x && !grad_weight) return;
  const int64_t cin_g = g.c_in / g.groups, cout_g = g.c_out / g.groups;
  const int64_t plane = g.height * g.width, positions = g.out_h * g.out_w;
  const int64_t taps = g.kernel_h * g.kernel_w;
  const int64_t rows = cin_g * taps;
  const bool pointwise = g.pointwise();
  if (g.batch == 0 || positions == 0 || cin_g == 0 || cout_g == 0) {
    // Nothing reaches the output: both gradients are zero.
    if (grad_x) std::fill(grad_x, grad_x + g.batch * g.c_in * plane, T(0));
    if (grad_weight) std::fill(grad_weight, grad_weight + g.c_out * rows, T(0));
    return;
  }
  if (grad_x && input_grad_is_a_convolution(g)) {
    T* flipped = thread_scratch<T>(2, g.c_out * rows);
    flip_weight(g, weight, flipped);
    conv2d_forward<T>(input_grad_geometry(g), grad_out, flipped, nullptr, grad_x);
    grad_x = nullptr;
    if (!grad_weight) return;
  }
  // Jobs own disjoint blocks of input channels: their columns of grad_weight and their planes of grad_x, so
  // the scatter-adds of col2im and the accumulation over the batch never meet another thread's.
  const int64_t threads = omp_get_max_threads();
  const int64_t blocks = std::min<int64_t>(cin_g, ceil_div(threads, g.groups));
  const int64_t block_channels = ceil_div(cin_g, blocks);
  const int64_t tile = tile_size(pointwise ? 1 : block_channels * taps, positions, 1, sizeof(T),
                                 grad_weight ? kMinWeightGradTile : kMinTile);
  const int64_t tiles = ceil_div(positions, tile);

#pragma omp parallel
  {
    const int64_t buffer = pointwise ? 0 : block_channels * taps * tile;
    T* cols = grad_weight && buffer ? thread_scratch<T>(0, buffer) : nullptr;
    T* grad_cols = grad_x && buffer ? thread_scratch<T>(1, buffer) : nullptr;
#pragma omp for schedule(dynamic, 1)
    for (int64_t job = 0; job < g.groups * blocks; ++job) {
      const int64_t grp = job / blocks;
      const int64_t c0 = job % blocks * block_channels, c1 = std::min(cin_g, c0 + block_channels);
      if (c0 >= c1) continue;
      const int64_t block_rows = (c1 - c0) * taps;
      const Im2colGeometry unfold = unfold_geometry(g, c1 - c0);
      const T* weight_g = weight ? weight + grp * cout_g * rows : nullptr;  // [cout_g, rows]
      T* grad_weight_g = grad_weight ? grad_weight + grp * cout_g * rows : nullptr;
      for (int64_t n = 0; n < g.batch; ++n) {
        const int64_t channel0 = n * g.c_in + grp * cin_g + c0;
        const T* grad_out_ng = grad_out + (n * g.c_out + grp * cout_g) * positions;  // [cout_g, OH*OW]
        if (grad_x && !pointwise) std::fill(grad_x + channel0 * plane, grad_x + (channel0 + c1 - c0) * plane, T(0));
        for (int64_t t = 0; t < tiles; ++t) {
          const int64_t p0 = t * tile, p1 = std::min(positions, p0 + tile), width = p1 - p0;
          if (grad_weight) {
            // grad_weight_g[:, block] (+)= grad_out_ng[:, p0:p1] * patches^T, patches: [block_rows, width]
            const T* patches = x + channel0 * plane + p0;
            int64_t ld = plane;
            if (!pointwise) {
              im2col(unfold, x + channel0 * plane, p0, p1, cols);
              patches = cols;
              ld = width;
            }
            const T beta = (n == 0 && t == 0) ? T(0) : T(1);
            gemm<T>(false, true, cout_g, block_rows, width, T(1), grad_out_ng + p0, positions, patches, ld, beta,
                    grad_weight_g + c0 * taps, rows);
          }
          if (grad_x) {
            // grad_patches [block_rows, width] = weight_g[:, block]^T * grad_out_ng[:, p0:p1]
            const T* w_block = weight_g + c0 * taps;
            if (pointwise) {
              gemm<T>(true, false, block_rows, width, cout_g, T(1), w_block, rows, grad_out_ng + p0, positions,
                      T(0), grad_x + channel0 * plane + p0, plane);
            } else {
              gemm<T>(true, false, block_rows, width, cout_g, T(1), w_block, rows, grad_out_ng + p0, positions,
                      T(0), grad_cols, width);
              col2im_add(unfold, grad_cols, p0, p1, grad_x + channel0 * plane);
            }
          }
        }
      }
    }
  }
}

template <typename T>
void conv2d_bias_grad(int64_t batch, int64_t channels, int64_t pixels, const T* grad_out, T* grad_bias) {
#pragma omp parallel for schedule(static)
  for (int64_t c = 0; c < channels; ++c) {
    T total = 0;
    for (int64_t n = 0; n < batch; ++n) {
      const T* row = grad_out + (n * channels + c) * pixels;
      for (int64_t p = 0; p < pixels; ++p) total += row[p];
    }
    grad_bias[c] = total;
  }
}

#define AFFCTX_INSTANTIATE(T)                                                                              \
  template void conv2d_forward<T>(const ConvGeometry&, const T*, const T*, const T*, T*);                  \
  template void conv2d_backward<T>(const ConvGeometry&, const T*, const T*, const T*, T*, T*);            \
  template void conv2d_bias_grad<T>(int64_t, int64_t, int64_t, const T*, T*);
AFFCTX_INSTANTIATE(float)
AFFCTX_INSTANTIATE(double)
#undef AFFCTX_INSTANTIATE

}  // namespace affctx::kernels
