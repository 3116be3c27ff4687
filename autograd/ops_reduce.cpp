// Sums and means, over everything or along axes. Reducing along axes is sum_to_shape onto the shape with those
// axes set to 1; its backward is broadcast_to back onto the input's shape.
#include <algorithm>

#include "autograd/op_checks.h"
#include "autograd/ops.h"
#include "autograd/parallel.h"
#include "autograd/reduce_kernel.h"

namespace affctx {
namespace {

// The input's shape with every reduced axis set to 1; throws on an axis out of range or given twice.
Shape keepdim_shape(const Shape& shape, const std::vector<int>& axes, const char* op) {
  Shape keep = shape;
  std::vector<bool> seen(shape.size(), false);
  for (int axis : axes) {
    const int a = normalize_axis(axis, static_cast<int>(shape.size()), op);
    check_shape(!seen[a], op, "axis " + std::to_string(axis) + " given twice for shape " + shape_str(shape));
    seen[a] = true;
    keep[a] = 1;
  }
  return keep;
}

template <typename T>
double sum_all(const TensorT<T>& x) {
  // Chunks of a fixed size, so the result does not depend on the number of threads.
  constexpr int64_t kChunk = 16384;
  const T* p = x.data();
  const int64_t n = x.numel();
  const int64_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<double> partial(chunks);
#pragma omp parallel for if (n >= kParallelMinElements)
  for (int64_t c = 0; c < chunks; ++c)
    partial[c] = kernels::sum_contiguous(p + c * kChunk, std::min(kChunk, n - c * kChunk));
  return kernels::sum_contiguous(partial.data(), chunks);
}

template <typename T>
Var<T> scaled_sum(const Var<T>& a, double scale, const char* op) {
  TensorT<T> out = TensorT<T>::scalar(static_cast<T>(sum_all(a.value()) * scale));
  const Shape shape = a.shape();
  return make_result<T>(out, {a}, [shape, scale](const TensorT<T>& g, GradSink<T>& sink) {
    sink.add(0, TensorT<T>(shape, static_cast<T>(g.item() * scale)));
  }, op);
}

template <typename T>
Var<T> scaled_sum(const Var<T>& a, const std::vector<int>& axes, bool keepdim, bool mean, const char* op) {
  const Shape shape = a.shape();
  const Shape keep = keepdim_shape(shape, axes, op);
  const double count = static_cast<double>(shape_numel(shape)) / std::max<int64_t>(shape_numel(keep), 1);
  const double scale = mean ? 1.0 / count : 1.0;
  TensorT<T> out = sum_to_shape(a.value(), keep);
  if (scale != 1.0 && out.storage_shared()) out = out.clone();  // nothing reduced: never scale the input in place
  if (scale != 1.0)
    for (int64_t i = 0; i < out.numel(); ++i) out[i] = static_cast<T>(out[i] * scale);
  // Without keepdim the reduced axes vanish, size-1 ones included.
  Shape out_shape;
  if (keepdim) {
    out_shape = keep;
  } else {
    std::vector<bool> reduced(shape.size(), false);
    for (int axis : axes) reduced[normalize_axis(axis, static_cast<int>(shape.size()), op)] = true;
    for (size_t d = 0; d < shape.size(); ++d)
      if (!reduced[d]) out_shape.push_back(shape[d]);
  }
  out = out.reshape(out_shape);
  return make_result<T>(out, {a}, [shape, keep, scale](const TensorT<T>& g, GradSink<T>& sink) {
    TensorT<T> gx = broadcast_to(g.reshape(keep), shape);
    if (scale != 1.0) {
      if (gx.storage_shared()) gx = gx.clone();
      T* p = gx.data();
      const int64_t n = gx.numel();
      const T s = static_cast<T>(scale);
#pragma omp parallel for if (n >= kParallelMinElements)
      for (int64_t i = 0; i < n; ++i) p[i] *= s;
    }
    sink.add(0, gx);
  }, op);
}

}  // namespace

template <typename T>
Var<T> sum(const Var<T>& a) {
  check_defined(a, "sum");
  return scaled_sum(a, 1.0, "sum");
}

template <typename T>
Var<T> mean(const Var<T>& a) {
  check_defined(a, "mean");
  check_shape(a.numel() > 0, "mean", "mean of an empty tensor " + shape_str(a.shape()));
  return scaled_sum(a, 1.0 / static_cast<double>(a.numel()), "mean");
}

template <typename T>
Var<T> sum(const Var<T>& a, const std::vector<int>& axes, bool keepdim) {
  check_defined(a, "sum");
  return scaled_sum(a, axes, keepdim, /*mean=*/false, "sum");
}

template <typename T>
Var<T> mean(const Var<T>& a, const std::vector<int>& axes, bool keepdim) {
  check_defined(a, "mean");
  return scaled_sum(a, axes, keepdim, /*mean=*/true, "mean");
}

#define AFFCTX_INSTANTIATE_REDUCE(T)                                        \
  template Var<T> sum<T>(const Var<T>&);                                    \
  template Var<T> mean<T>(const Var<T>&);                                   \
  template Var<T> sum<T>(const Var<T>&, const std::vector<int>&, bool);     \
  template Var<T> mean<T>(const Var<T>&, const std::vector<int>&, bool);
AFFCTX_INSTANTIATE_REDUCE(float)
AFFCTX_INSTANTIATE_REDUCE(double)

}  // namespace affctx
