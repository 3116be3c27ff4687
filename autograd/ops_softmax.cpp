// softmax and log_softmax along an axis. Both save only their output (a raw tensor):
//   softmax:      y = e^x / sum e^x,  dx = y * (g - sum_c g y)
//   log_softmax:  y = x - lse(x),     dx = g - e^y * sum_c g
#include "autograd/op_checks.h"
#include "autograd/ops.h"
#include "autograd/softmax_kernel.h"

namespace affctx {

template <typename T>
Var<T> softmax(const Var<T>& a, int axis) {
  check_defined(a, "softmax");
  const AxisView l = axis_view(a.shape(), normalize_axis(axis, a.dim(), "softmax"));
  TensorT<T> out(a.shape());
  kernels::softmax_lanes(a.value().data(), out.data(), l.outer, l.size, l.inner);
  const TensorT<T> y = out;
  return make_result<T>(out, {a}, [y, l](const TensorT<T>& g, GradSink<T>& sink) {
    TensorT<T> gx(y.shape());
    const T* py = y.data();
    const T* pg = g.data();
    T* px = gx.data();
    kernels::for_each_lane_block(l.outer, l.size, l.inner, [&](int64_t o, int64_t i0, int64_t i1) {
      const int64_t base = o * l.size * l.inner;
      std::vector<T> dot(i1 - i0, T(0));
      for (int64_t c = 0; c < l.size; ++c)
        for (int64_t i = i0; i < i1; ++i) dot[i - i0] += pg[base + c * l.inner + i] * py[base + c * l.inner + i];
      for (int64_t c = 0; c < l.size; ++c)
        for (int64_t i = i0; i < i1; ++i) {
          const int64_t k = base + c * l.inner + i;
          px[k] = py[k] * (pg[k] - dot[i - i0]);
        }
    });
    sink.add(0, gx);
  }, "softmax");
}

template <typename T>
Var<T> log_softmax(const Var<T>& a, int axis) {
  check_defined(a, "log_softmax");
  const AxisView l = axis_view(a.shape(), normalize_axis(axis, a.dim(), "log_softmax"));
  TensorT<T> out(a.shape());
  kernels::log_softmax_lanes(a.value().data(), out.data(), l.outer, l.size, l.inner);
  const TensorT<T> y = out;
  return make_result<T>(out, {a}, [y, l](const TensorT<T>& g, GradSink<T>& sink) {
    TensorT<T> gx(y.shape());
    const T* py = y.data();
    const T* pg = g.data();
    T* px = gx.data();
    kernels::for_each_lane_block(l.outer, l.size, l.inner, [&](int64_t o, int64_t i0, int64_t i1) {
      const int64_t base = o * l.size * l.inner;
      std::vector<T> gsum(i1 - i0, T(0));
      for (int64_t c = 0; c < l.size; ++c)
        for (int64_t i = i0; i < i1; ++i) gsum[i - i0] += pg[base + c * l.inner + i];
      for (int64_t c = 0; c < l.size; ++c)
        for (int64_t i = i0; i < i1; ++i) {
          const int64_t k = base + c * l.inner + i;
          px[k] = pg[k] - std::exp(py[k]) * gsum[i - i0];
        }
    });
    sink.add(0, gx);
  }, "log_softmax");
}

#define AFFCTX_INSTANTIATE_SOFTMAX(T)                 \
  template Var<T> softmax<T>(const Var<T>&, int);     \
  template Var<T> log_softmax<T>(const Var<T>&, int);
AFFCTX_INSTANTIATE_SOFTMAX(float)
AFFCTX_INSTANTIATE_SOFTMAX(double)

}  // namespace affctx
