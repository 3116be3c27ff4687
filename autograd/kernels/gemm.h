// General matrix multiply on plain row-major pointers: the one place the engine's matrix products go through, so
// the backend (Eigen's GEMM) can be measured and swapped without touching an op.
#pragma once

#include <cstdint>

namespace affctx::kernels {

// C = alpha * op(A) * op(B) + beta * C, all row-major. op(A) is [m, k] (A is stored [k, m] when trans_a),
// op(B) is [k, n] (B stored [n, k] when trans_b), C is [m, n]; ld* are the row strides of the stored matrices.
// With beta == 0, C is overwritten and need not be initialised (NaNs in it do not propagate).
// Threading: called outside an OpenMP parallel region, the product uses Eigen's threads; called inside one, it
// runs on the calling thread only, so an op threads at exactly one level.
template <typename T>
void gemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, T alpha, const T* a, int64_t lda,
          const T* b, int64_t ldb, T beta, T* c, int64_t ldc);

}  // namespace affctx::kernels
