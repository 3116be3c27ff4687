// Summing a contiguous run of values into a double, shared by sum_to_shape and the reductions; no autograd here.
#pragma once

#include <cstdint>

namespace affctx::kernels {

// Sum of p[0..n) accumulated in double. Eight independent partial sums break the add-latency chain of a single
// accumulator (about 4x faster on long runs; strict IEEE order forbids the compiler from doing it for us), and
// are more accurate as well.
template <typename T>
double sum_contiguous(const T* p, int64_t n) {
  double part[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int64_t i = 0;
  for (; i + 8 <= n; i += 8)
    for (int k = 0; k < 8; ++k) part[k] += p[i + k];
  double s = 0;
  for (; i < n; ++i) s += p[i];
  return s + ((part[0] + part[1]) + (part[2] + part[3])) + ((part[4] + part[5]) + (part[6] + part[7]));
}

}  // namespace affctx::kernels
