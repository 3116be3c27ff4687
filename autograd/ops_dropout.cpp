// Inverted dropout: the surviving elements are scaled by 1/(1-p) in training, so inference is the identity and
// needs no rescaling. The mask is drawn serially from the caller's Rng, so a seed reproduces it exactly.
#include <stdexcept>
#include <string>

#include "autograd/op_checks.h"
#include "autograd/ops.h"
#include "autograd/parallel.h"

namespace affctx {

template <typename T>
Var<T> dropout(const Var<T>& a, double p, bool training, Rng& rng) {
  check_defined(a, "dropout");
  if (!(p >= 0.0 && p < 1.0))
    throw std::invalid_argument("dropout: probability p = " + std::to_string(p) + " must be in [0, 1)");
  if (!training || p == 0.0) return a;
  // mask: [a.shape], each entry 0 (dropped) or 1/(1-p) (kept); it is also the backward's only saved tensor.
  TensorT<T> mask(a.shape());
  const T keep_scale = static_cast<T>(1.0 / (1.0 - p));
  for (int64_t i = 0; i < mask.numel(); ++i) mask[i] = rng.uniform() < p ? T(0) : keep_scale;
  TensorT<T> out(a.shape());
  const T* px = a.value().data();
  const T* pm = mask.data();
  T* po = out.data();
  const int64_t n = out.numel();
#pragma omp parallel for if (n >= kParallelMinElements)
  for (int64_t i = 0; i < n; ++i) po[i] = px[i] * pm[i];
  return make_result<T>(out, {a}, [mask](const TensorT<T>& g, GradSink<T>& sink) {
    TensorT<T> gx(g.shape());
    const T* pg = g.data();
    const T* pm = mask.data();
    T* pgx = gx.data();
    const int64_t n = g.numel();
#pragma omp parallel for if (n >= kParallelMinElements)
    for (int64_t i = 0; i < n; ++i) pgx[i] = pg[i] * pm[i];
    sink.add(0, gx);
  }, "dropout");
}

template Var<float> dropout<float>(const Var<float>&, double, bool, Rng&);
template Var<double> dropout<double>(const Var<double>&, double, bool, Rng&);

}  // namespace affctx
