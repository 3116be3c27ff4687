// The plain-pointer kernels under the ops: GEMM with every transpose flag, strides and beta; im2col and col2im
// as exact adjoints over arbitrary tiles; GEMM called from inside an OpenMP region.
#include <gtest/gtest.h>
#include <omp.h>

#include "autograd/kernels/gemm.h"
#include "autograd/kernels/im2col.h"
#include "tests/autograd/conv_test_util.h"

namespace affctx {
namespace {

using reference::random_tensor;

// C = alpha op(A) op(B) + beta C with padded leading dimensions, against the direct triple loop.
TEST(Gemm, EveryTransposeWithStridesAlphaBeta) {
  Rng rng(1);
  const int64_t m = 5, n = 7, k = 3, pad = 2;
  for (int ta = 0; ta < 2; ++ta)
    for (int tb = 0; tb < 2; ++tb) {
      SCOPED_TRACE(::testing::Message() << "trans_a " << ta << " trans_b " << tb);
      const int64_t a_rows = ta ? k : m, a_cols = ta ? m : k, b_rows = tb ? n : k, b_cols = tb ? k : n;
      const int64_t lda = a_cols + pad, ldb = b_cols + pad, ldc = n + pad;
      const TensorD a = random_tensor<double>({a_rows, lda}, rng), b = random_tensor<double>({b_rows, ldb}, rng);
      TensorD c = random_tensor<double>({m, ldc}, rng);
      const TensorD c0 = c.clone();
      kernels::gemm<double>(ta, tb, m, n, k, 0.5, a.data(), lda, b.data(), ldb, 2.0, c.data(), ldc);
      for (int64_t i = 0; i < m; ++i)
        for (int64_t j = 0; j < ldc; ++j) {
          if (j >= n) {  // the padding of C is never written
            EXPECT_EQ(c[i * ldc + j], c0[i * ldc + j]);
            continue;
          }
          double s = 0;
          for (int64_t l = 0; l < k; ++l)
            s += (ta ? a[l * lda + i] : a[i * lda + l]) * (tb ? b[j * ldb + l] : b[l * ldb + j]);
          EXPECT_NEAR(c[i * ldc + j], 0.5 * s + 2.0 * c0[i * ldc + j], 1e-12);
        }
    }
}

TEST(Gemm, BetaZeroIgnoresGarbageInC) {
  std::vector<float> a = {1, 2}, b = {3, 4}, c = {std::nanf("")};
  kernels::gemm<float>(false, false, 1, 1, 2, 1.0f, a.data(), 2, b.data(), 1, 0.0f, c.data(), 1);
  EXPECT_FLOAT_EQ(c[0], 11.0f);
}

// Every thread runs its own product at once (the situation inside a conv's OpenMP loop): results stay exact.
TEST(Gemm, ConcurrentCallsInsideAParallelRegion) {
  Rng rng(2);
  const int64_t m = 64, n = 80, k = 96, copies = 8;
  const TensorD a = random_tensor<double>({m, k}, rng), b = random_tensor<double>({k, n}, rng);
  TensorD serial({m, n});
  kernels::gemm<double>(false, false, m, n, k, 1.0, a.data(), k, b.data(), n, 0.0, serial.data(), n);
  // One buffer per thread: copies of one TensorD handle would share its buffer (and race).
  std::vector<TensorD> outs;
  for (int64_t i = 0; i < copies; ++i) outs.emplace_back(Shape{m, n});
#pragma omp parallel for num_threads(2)
  for (int64_t i = 0; i < copies; ++i)
    kernels::gemm<double>(false, false, m, n, k, 1.0, a.data(), k, b.data(), n, 0.0, outs[i].data(), n);
  for (const auto& o : outs) EXPECT_LT(reference::max_abs_diff(o, serial), 1e-12);
}

// <im2col(x), c> == <x, col2im(c)> on tiles that start and end inside output rows, for strided, padded,
// dilated geometries; and tiles concatenate to the full unfolding.
TEST(Im2col, TilesAreAdjointAndConsistent) {
  Rng rng(3);
  kernels::Im2colGeometry g;
  g.channels = 3, g.height = 9, g.width = 7, g.kernel_h = 3, g.kernel_w = 2;
  g.stride_y = 2, g.stride_x = 1, g.pad_y = 2, g.pad_x = 1, g.dilation_y = 2, g.dilation_x = 3;
  g.out_h = (g.height + 2 * g.pad_y - g.dilation_y * (g.kernel_h - 1) - 1) / g.stride_y + 1;
  g.out_w = (g.width + 2 * g.pad_x - g.dilation_x * (g.kernel_w - 1) - 1) / g.stride_x + 1;
  const int64_t positions = g.positions(), rows = g.rows();
  const TensorD x = random_tensor<double>({g.channels, g.height, g.width}, rng);
  TensorD full({rows, positions});
  kernels::im2col(g, x.data(), 0, positions, full.data());
  const int64_t bounds[] = {0, 3, 4, 11, positions};
  for (int t = 0; t + 1 < 5; ++t) {
    const int64_t p0 = bounds[t], p1 = bounds[t + 1], width = p1 - p0;
    TensorD tile({rows, width});
    kernels::im2col(g, x.data(), p0, p1, tile.data());
    for (int64_t r = 0; r < rows; ++r)
      for (int64_t p = 0; p < width; ++p) EXPECT_EQ(tile[r * width + p], full[r * positions + p0 + p]);
    const TensorD c = random_tensor<double>({rows, width}, rng);
    TensorD folded({g.channels, g.height, g.width});
    kernels::col2im_add(g, c.data(), p0, p1, folded.data());
    EXPECT_NEAR(reference::dot(tile, c), reference::dot(x, folded), 1e-12);
  }
  // Spot-check one tap against the definition: row (c=1, ky=2, kx=1), position (oy=1, ox=2).
  const int64_t r = (1 * 3 + 2) * 2 + 1, p = 1 * g.out_w + 2;
  const int64_t iy = 1 * 2 - 2 + 2 * 2, ix = 2 - 1 + 1 * 3;
  EXPECT_EQ(full[r * positions + p], x[(1 * g.height + iy) * g.width + ix]);
}

}  // namespace
}  // namespace affctx
