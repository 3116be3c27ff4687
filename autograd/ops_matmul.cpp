// matmul, bmm, linear: forward and backward side by side, all products through kernels::gemm.
#include "autograd/flops.h"
#include "autograd/kernels/gemm.h"
#include "autograd/ops.h"

namespace affctx {

using kernels::gemm;

template <typename T>
Var<T> matmul(const Var<T>& a, const Var<T>& b) {
  check_shape(a.dim() == 2 && b.dim() == 2 && a.size(1) == b.size(0), "matmul",
              "a " + shape_str(a.shape()) + " and b " + shape_str(b.shape()) + ": need [M, K] and [K, N]");
  const int64_t m = a.size(0), k = a.size(1), n = b.size(1);
  TensorT<T> out({m, n});  // a: [M, K], b: [K, N] -> out: [M, N]
  gemm<T>(false, false, m, n, k, T(1), a.value().data(), k, b.value().data(), n, T(0), out.data(), n);
  count_flops(2.0 * m * n * k);
  // Save only the factor each gradient needs: grad_a needs b, grad_b needs a.
  TensorT<T> saved_a = b.requires_grad() ? a.value() : TensorT<T>();
  TensorT<T> saved_b = a.requires_grad() ? b.value() : TensorT<T>();
  return make_result<T>(out, {a, b}, [saved_a, saved_b, m, n, k](const TensorT<T>& g, GradSink<T>& sink) {
    if (sink.needs(0)) {  // grad_a [M, K] = g [M, N] * b^T
      TensorT<T> ga({m, k});
      gemm<T>(false, true, m, k, n, T(1), g.data(), n, saved_b.data(), n, T(0), ga.data(), k);
      sink.add(0, ga);
    }
    if (sink.needs(1)) {  // grad_b [K, N] = a^T * g
      TensorT<T> gb({k, n});
      gemm<T>(true, false, k, n, m, T(1), saved_a.data(), k, g.data(), n, T(0), gb.data(), n);
      sink.add(1, gb);
    }
  }, "matmul");
}

namespace {

// out[i] = op(a[i]) * op(b[i]) for i < batch, each a plain gemm. Many small products share the threads
// (single-threaded GEMMs inside the loop); a single product keeps the GEMM's own threads.
template <typename T>
void batched_gemm(int64_t batch, bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const T* a,
                  int64_t lda, const T* b, int64_t ldb, T* c) {
#pragma omp parallel for schedule(static) if (batch > 1)
  for (int64_t i = 0; i < batch; ++i) {
    gemm<T>(trans_a, trans_b, m, n, k, T(1), a + i * m * k, lda, b + i * k * n, ldb, T(0), c + i * m * n, n);
  }
}

}  // namespace

template <typename T>
Var<T> bmm(const Var<T>& a, const Var<T>& b) {
  check_shape(a.dim() == 3 && b.dim() == 3 && a.size(0) == b.size(0) && a.size(2) == b.size(1), "bmm",
              "a " + shape_str(a.shape()) + " and b " + shape_str(b.shape()) + ": need [B, M, K] and [B, K, N]");
  const int64_t batch = a.size(0), m = a.size(1), k = a.size(2), n = b.size(2);
  TensorT<T> out({batch, m, n});  // a: [B, M, K], b: [B, K, N] -> out: [B, M, N]
  batched_gemm<T>(batch, false, false, m, n, k, a.value().data(), k, b.value().data(), n, out.data());
  count_flops(2.0 * batch * m * n * k);
  TensorT<T> saved_a = b.requires_grad() ? a.value() : TensorT<T>();
  TensorT<T> saved_b = a.requires_grad() ? b.value() : TensorT<T>();
  return make_result<T>(out, {a, b}, [saved_a, saved_b, batch, m, n, k](const TensorT<T>& g, GradSink<T>& sink) {
    if (sink.needs(0)) {  // grad_a[i] [M, K] = g[i] [M, N] * b[i]^T
      TensorT<T> ga({batch, m, k});
      batched_gemm<T>(batch, false, true, m, k, n, g.data(), n, saved_b.data(), n, ga.data());
      sink.add(0, ga);
    }
    if (sink.needs(1)) {  // grad_b[i] [K, N] = a[i]^T * g[i]
      TensorT<T> gb({batch, k, n});
      batched_gemm<T>(batch, true, false, k, n, m, saved_a.data(), k, g.data(), n, gb.data());
      sink.add(1, gb);
    }
  }, "bmm");
}

template <typename T>
Var<T> linear(const Var<T>& x, const Var<T>& weight, const Var<T>& bias) {
  check_shape(x.dim() == 2 && weight.dim() == 2 && x.size(1) == weight.size(1), "linear",
              "x " + shape_str(x.shape()) + " and weight " + shape_str(weight.shape()) +
                  ": need [N, in] and [out, in]");
  const int64_t rows = x.size(0), in = x.size(1), out_features = weight.size(0);
  check_shape(!bias.defined() || (bias.dim() == 1 && bias.size(0) == out_features), "linear",
              "bias " + (bias.defined() ? shape_str(bias.shape()) : std::string("[]")) + " for weight " +
                  shape_str(weight.shape()) + ": need [out]");
  TensorT<T> out({rows, out_features});  // x: [N, in], weight: [out, in] -> out: [N, out] = x * weight^T + bias
  gemm<T>(false, true, rows, out_features, in, T(1), x.value().data(), in, weight.value().data(), in, T(0),
          out.data(), out_features);
  count_flops(2.0 * rows * out_features * in);
  if (bias.defined()) {
    const T* b = bias.value().data();
    for (int64_t r = 0; r < rows; ++r) {
      T* row = out.data() + r * out_features;
      for (int64_t o = 0; o < out_features; ++o) row[o] += b[o];
    }
  }
  TensorT<T> saved_x = weight.requires_grad() ? x.value() : TensorT<T>();
  TensorT<T> saved_w = x.requires_grad() ? weight.value() : TensorT<T>();
  return make_result<T>(out, {x, weight, bias},
                        [saved_x, saved_w, rows, in, out_features](const TensorT<T>& g, GradSink<T>& sink) {
    if (sink.needs(0)) {  // grad_x [N, in] = g [N, out] * weight
      TensorT<T> gx({rows, in});
      gemm<T>(false, false, rows, in, out_features, T(1), g.data(), out_features, saved_w.data(), in, T(0),
              gx.data(), in);
      sink.add(0, gx);
    }
    if (sink.needs(1)) {  // grad_weight [out, in] = g^T * x
      TensorT<T> gw({out_features, in});
      gemm<T>(true, false, out_features, in, rows, T(1), g.data(), out_features, saved_x.data(), in, T(0),
              gw.data(), in);
      sink.add(1, gw);
    }
    if (sink.needs(2)) {  // grad_bias [out] = column sums of g
      TensorT<T> gb({out_features});
      for (int64_t r = 0; r < rows; ++r) {
        const T* row = g.data() + r * out_features;
        for (int64_t o = 0; o < out_features; ++o) gb[o] += row[o];
      }
      sink.add(2, gb);
    }
  }, "linear");
}

#define AFFCTX_INSTANTIATE(T)                                      \
  template Var<T> matmul<T>(const Var<T>&, const Var<T>&);         \
  template Var<T> bmm<T>(const Var<T>&, const Var<T>&);            \
  template Var<T> linear<T>(const Var<T>&, const Var<T>&, const Var<T>&);
AFFCTX_INSTANTIATE(float)
AFFCTX_INSTANTIATE(double)
#undef AFFCTX_INSTANTIATE

}  // namespace affctx
