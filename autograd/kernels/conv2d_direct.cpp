#include "autograd/kernels/conv2d_direct.h"

#include <omp.h>

#include <algorithm>
#include <cstring>
#include <vector>

namespace affctx::kernels {
namespace {

// Above this many unfolded rows per group the GEMM path reuses each patch enough to win (measured on the VGG
// shapes: 64 and 128 channels x 3x3 run faster direct, 256 is even, 512 is faster through GEMM).
constexpr int64_t kDirectMaxRows = 1200;
// Output channels per register block: with one 64-byte vector of pixels each, 8 accumulators.
constexpr int64_t kChannelBlock = 8;

int64_t ceil_div(int64_t a, int64_t b) { return (a + b - 1) / b; }

// A padded copy larger than this is freed after the call instead of being kept for the next one.
constexpr size_t kKeptPaddedBytes = size_t(64) << 20;

// The calling thread's buffers, kept between calls so their pages stay mapped.
template <typename T>
std::vector<T>& thread_buffer(int slot) {
  thread_local std::vector<T> buffers[2];
  return buffers[slot];
}

// One vector of V pixels (64 bytes; GCC/Clang vector extension, so the accumulators stay in registers whatever
// the compiler's auto-vectoriser would choose).
template <typename T>
struct PixelVector;
template <>
struct PixelVector<float> {
  typedef float type __attribute__((vector_size(64)));
};
template <>
struct PixelVector<double> {
  typedef double type __attribute__((vector_size(64)));
};
template <typename T>
using Pixels = typename PixelVector<T>::type;

template <typename T>
inline Pixels<T> load_pixels(const T* p) {
  Pixels<T> v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}

// One output row segment of kChannelBlock channels: acc[j][v] = sum over (ci, ky, kx) of
// packed_w[ci, ky, kx, j] * padded[ci, oy + ky*dy, ox0 + v + kx*dx].
template <typename T>
inline void accumulate_block(const T* padded, int64_t padded_plane, int64_t padded_w, int64_t cin_g, int64_t kh,
                             int64_t kw, int dy, int dx, const T* packed_w, Pixels<T> (&acc)[kChannelBlock]) {
  for (int64_t j = 0; j < kChannelBlock; ++j) acc[j] = Pixels<T>{};
  for (int64_t ci = 0; ci < cin_g; ++ci) {
    for (int64_t ky = 0; ky < kh; ++ky) {
      const T* row = padded + ci * padded_plane + ky * dy * padded_w;
      for (int64_t kx = 0; kx < kw; ++kx) {
        const Pixels<T> in = load_pixels(row + kx * dx);
        const T* w = packed_w + ((ci * kh + ky) * kw + kx) * kChannelBlock;
        for (int64_t j = 0; j < kChannelBlock; ++j) acc[j] += w[j] * in;
      }
    }
  }
}

}  // namespace

bool conv2d_direct_applies(const ConvGeometry& g) {
  return g.stride_y == 1 && g.stride_x == 1 && !g.pointwise() && (g.c_in / g.groups) * g.kernel_h * g.kernel_w <= kDirectMaxRows &&
         g.c_out / g.groups >= kChannelBlock / 2;
}

template <typename T>
void conv2d_direct_forward(const ConvGeometry& g, const T* x, const T* weight, const T* bias, T* out) {
  constexpr int V = sizeof(Pixels<T>) / sizeof(T);
  const int64_t cin_g = g.c_in / g.groups, cout_g = g.c_out / g.groups;
  const int64_t taps = g.kernel_h * g.kernel_w, rows = cin_g * taps;
  const int64_t plane = g.height * g.width, positions = g.out_h * g.out_w;
  // Zero-padded input: every tap of every output pixel (and of the vector tail past the row end) is in range.
  const int64_t padded_h = g.height + 2 * g.pad_y, padded_w = g.width + 2 * g.pad_x;
  const int64_t padded_plane = padded_h * padded_w;
  const int64_t blocks = ceil_div(cout_g, kChannelBlock);
  std::vector<T>& padded = thread_buffer<T>(0);
  std::vector<T>& packed = thread_buffer<T>(1);
  padded.assign(g.batch * g.c_in * padded_plane + V + padded_w, T(0));
  // weight [c_out, cin_g, KH, KW] -> packed [groups, blocks, cin_g, KH, KW, kChannelBlock], zero past c_out
  packed.assign(g.groups * blocks * rows * kChannelBlock, T(0));
  for (int64_t grp = 0; grp < g.groups; ++grp)
    for (int64_t co = 0; co < cout_g; ++co)
      for (int64_t r = 0; r < rows; ++r)
        packed[((grp * blocks + co / kChannelBlock) * rows + r) * kChannelBlock + co % kChannelBlock] =
            weight[(grp * cout_g + co) * rows + r];
  T* padded_data = padded.data();
  const T* packed_data = packed.data();

#pragma omp parallel
  {
#pragma omp for schedule(static)
    for (int64_t nc = 0; nc < g.batch * g.c_in; ++nc)
      for (int64_t y = 0; y < g.height; ++y)
        std::copy(x + nc * plane + y * g.width, x + nc * plane + (y + 1) * g.width,
                  padded_data + nc * padded_plane + (y + g.pad_y) * padded_w + g.pad_x);
    // Jobs: (image, group, channel block, output row); each writes its own output rows.
#pragma omp for schedule(dynamic, 4)
    for (int64_t job = 0; job < g.batch * g.groups * blocks * g.out_h; ++job) {
      const int64_t oy = job % g.out_h, b = job / g.out_h % blocks;
      const int64_t grp = job / (g.out_h * blocks) % g.groups, n = job / (g.out_h * blocks * g.groups);
      const T* in = padded_data + (n * g.c_in + grp * cin_g) * padded_plane + oy * padded_w;
      const T* w = packed_data + (grp * blocks + b) * rows * kChannelBlock;
      const int64_t co0 = grp * cout_g + b * kChannelBlock;
      const int64_t channels = std::min<int64_t>(kChannelBlock, cout_g - b * kChannelBlock);
      Pixels<T> acc[kChannelBlock];
      for (int64_t ox0 = 0; ox0 < g.out_w; ox0 += V) {
        accumulate_block<T>(in + ox0, padded_plane, padded_w, cin_g, g.kernel_h, g.kernel_w, g.dilation_y,
                               g.dilation_x, w, acc);
        const int64_t count = std::min<int64_t>(V, g.out_w - ox0);
        for (int64_t j = 0; j < channels; ++j) {
          T* dst = out + (n * g.c_out + co0 + j) * positions + oy * g.out_w + ox0;
          T lanes[V];
          std::memcpy(lanes, &acc[j], sizeof(lanes));
          const T b0 = bias ? bias[co0 + j] : T(0);
          for (int64_t v = 0; v < count; ++v) dst[v] = lanes[v] + b0;
        }
      }
    }
  }
  if (padded.capacity() * sizeof(T) > kKeptPaddedBytes) std::vector<T>().swap(padded);
}

template void conv2d_direct_forward<float>(const ConvGeometry&, const float*, const float*, const float*, float*);
template void conv2d_direct_forward<double>(const ConvGeometry&, const double*, const double*, const double*,
                                            double*);

}  // namespace affctx::kernels
