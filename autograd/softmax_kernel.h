// Softmax loops over raw arrays, shared by the softmax ops and the softmax-based losses; no autograd here.
// A tensor is seen as [outer, classes, inner] around the softmax axis: each (outer, inner) pair is one "lane"
// whose `classes` values are normalised. Lanes are walked in blocks of consecutive inner positions, so the loop
// over a block is contiguous in memory whatever the axis, and blocks split across threads.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "autograd/parallel.h"

namespace affctx::kernels {

constexpr int64_t kLaneBlock = 256;

// Calls f(o, i0, i1) for every block of lanes: outer index o, inner positions [i0, i1). Blocks never share an
// element, so f may write its lanes freely.
template <typename F>
void for_each_lane_block(int64_t outer, int64_t classes, int64_t inner, F f) {
  const int64_t blocks_per_outer = (inner + kLaneBlock - 1) / kLaneBlock;
  const int64_t blocks = outer * blocks_per_outer;
#pragma omp parallel for if (outer * classes * inner >= kParallelMinElements)
  for (int64_t b = 0; b < blocks; ++b) {
    const int64_t o = b / blocks_per_outer;
    const int64_t i0 = (b % blocks_per_outer) * kLaneBlock;
    f(o, i0, std::min(inner, i0 + kLaneBlock));
  }
}

// x, out: [outer, classes, inner] -> out = log_softmax(x) along classes (max subtracted, so exp never overflows).
template <typename T>
void log_softmax_lanes(const T* x, T* out, int64_t outer, int64_t classes, int64_t inner) {
  for_each_lane_block(outer, classes, inner, [&](int64_t o, int64_t i0, int64_t i1) {
    const int64_t w = i1 - i0;
    std::vector<T> max_v(w, -std::numeric_limits<T>::infinity());
    std::vector<T> sum_e(w, T(0));
    const T* xo = x + o * classes * inner;
    T* oo = out + o * classes * inner;
    for (int64_t c = 0; c < classes; ++c)
      for (int64_t i = 0; i < w; ++i) max_v[i] = std::max(max_v[i], xo[c * inner + i0 + i]);
    for (int64_t c = 0; c < classes; ++c)
      for (int64_t i = 0; i < w; ++i) sum_e[i] += std::exp(xo[c * inner + i0 + i] - max_v[i]);
    for (int64_t i = 0; i < w; ++i) sum_e[i] = std::log(sum_e[i]);
    // (x - max) - log sum e^(x - max): subtracting the large max first keeps float precision for huge logits.
    for (int64_t c = 0; c < classes; ++c)
      for (int64_t i = 0; i < w; ++i) oo[c * inner + i0 + i] = (xo[c * inner + i0 + i] - max_v[i]) - sum_e[i];
  });
}

// x, out: [outer, classes, inner] -> out = softmax(x) along classes.
template <typename T>
void softmax_lanes(const T* x, T* out, int64_t outer, int64_t classes, int64_t inner) {
  for_each_lane_block(outer, classes, inner, [&](int64_t o, int64_t i0, int64_t i1) {
    const int64_t w = i1 - i0;
    std::vector<T> max_v(w, -std::numeric_limits<T>::infinity());
    std::vector<T> sum_e(w, T(0));
    const T* xo = x + o * classes * inner;
    T* oo = out + o * classes * inner;
    for (int64_t c = 0; c < classes; ++c)
      for (int64_t i = 0; i < w; ++i) max_v[i] = std::max(max_v[i], xo[c * inner + i0 + i]);
    for (int64_t c = 0; c < classes; ++c)
      for (int64_t i = 0; i < w; ++i) {
        const T e = std::exp(xo[c * inner + i0 + i] - max_v[i]);
        oo[c * inner + i0 + i] = e;
        sum_e[i] += e;
      }
    for (int64_t c = 0; c < classes; ++c)
      for (int64_t i = 0; i < w; ++i) oo[c * inner + i0 + i] /= sum_e[i];
  });
}

}  // namespace affctx::kernels
