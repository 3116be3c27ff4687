// Losses, each fused into one op returning a scalar: the fused backward is both cheaper and more stable than
// the chain of primitives (softmax then log then gather, or sigmoid then log).
//   softmax_cross_entropy  d/dx = (softmax - onehot) / count on non-ignored lanes
//   soft_cross_entropy     d/dx = (softmax * sum_c t - t) / count;  kl_div has the same gradient
//   bce_with_logits        d/dx = w (sigmoid(x) - t) / normalizer
//   smooth_l1              d/dp = outside_w * inside_w * dl/dd / normalizer
#include <cmath>
#include <stdexcept>
#include <string>

#include "autograd/op_checks.h"
#include "autograd/ops.h"
#include "autograd/softmax_kernel.h"

namespace affctx {
namespace {

// logits [N, C, ...] are walked as axis_view(shape, 1): [outer = N, size = C classes, inner = prod(...)].

template <typename T>
TensorT<T> log_softmax_of(const TensorT<T>& logits, const AxisView& l) {
  TensorT<T> logp(logits.shape());
  kernels::log_softmax_lanes(logits.data(), logp.data(), l.outer, l.size, l.inner);
  return logp;
}

void check_same_shape(const Shape& a, const Shape& b, const char* op, const char* what) {
  check_shape(a == b, op, std::string(what) + " " + shape_str(b) + " does not match the input " + shape_str(a));
}

// Throws std::invalid_argument naming `op` unless every value of `t` is finite and >= 0.
template <typename T>
void check_non_negative(const TensorT<T>& t, const char* op, const char* what) {
  for (int64_t i = 0; i < t.numel(); ++i)
    if (!(t[i] >= T(0) && std::isfinite(t[i])))
      throw std::invalid_argument(std::string(op) + ": " + what + " element " + std::to_string(i) + " is " +
                                  std::to_string(t[i]) + "; expected a finite value >= 0");
}

// The result of soft_cross_entropy and kl_div: both differ only by a constant (the target's entropy).
template <typename T>
Var<T> soft_target_loss(const Var<T>& logits, const TensorT<T>& target, int axis, bool subtract_entropy,
                        const char* op) {
  check_defined(logits, op);
  check_same_shape(logits.shape(), target.shape(), op, "target");
  const AxisView l = axis_view(logits.shape(), normalize_axis(axis, logits.dim(), op));
  check_non_negative(target, op, "target");
  const TensorT<T> logp = log_softmax_of(logits.value(), l);
  const T* pt = target.data();
  const T* pl = logp.data();
  // Per lane: sum_c t; the lane counts when it is > 0 (an all-zero target marks an ignored element).
  TensorT<T> target_sum({l.lanes()});
  double total = 0;
  int64_t count = 0;
  for (int64_t o = 0; o < l.outer; ++o)
    for (int64_t i = 0; i < l.inner; ++i) {
      double tsum = 0, lane = 0;
      for (int64_t c = 0; c < l.size; ++c) {
        const int64_t k = (o * l.size + c) * l.inner + i;
        tsum += pt[k];
        if (pt[k] > T(0)) lane += pt[k] * ((subtract_entropy ? std::log(double(pt[k])) : 0.0) - pl[k]);
      }
      target_sum[o * l.inner + i] = static_cast<T>(tsum);
      if (tsum > 0) {
        total += lane;
        ++count;
      }
    }
  TensorT<T> out = TensorT<T>::scalar(count ? static_cast<T>(total / count) : T(0));
  return make_result<T>(out, {logits}, [logp, target, target_sum, l, count](const TensorT<T>& g,
                                                                           GradSink<T>& sink) {
    TensorT<T> gx(logp.shape());
    if (count) {
      const T scale = static_cast<T>(g.item() / count);
      const T* pl = logp.data();
      const T* pt = target.data();
      T* px = gx.data();
      for (int64_t o = 0; o < l.outer; ++o)
        for (int64_t c = 0; c < l.size; ++c)
          for (int64_t i = 0; i < l.inner; ++i) {
            const int64_t k = (o * l.size + c) * l.inner + i;
            px[k] = scale * (std::exp(pl[k]) * target_sum[o * l.inner + i] - pt[k]);
          }
    }
    sink.add(0, gx);
  }, op);
}

}  // namespace

template <typename T>
Var<T> softmax_cross_entropy(const Var<T>& logits, const std::vector<int>& labels, int ignore_label) {
  const char* op = "softmax_cross_entropy";
  check_defined(logits, op);
  check_shape(logits.dim() >= 2, op, "logits " + shape_str(logits.shape()) + " need a class axis: [N, C, ...]");
  const AxisView l = axis_view(logits.shape(), 1);
  check_shape(static_cast<int64_t>(labels.size()) == l.lanes(), op,
              std::to_string(labels.size()) + " labels for logits " + shape_str(logits.shape()) + " (expected " +
                  std::to_string(l.lanes()) + ")");
  for (size_t k = 0; k < labels.size(); ++k)
    if (labels[k] != ignore_label && (labels[k] < 0 || labels[k] >= l.size))
      throw std::invalid_argument(std::string(op) + ": label " + std::to_string(labels[k]) + " at position " +
                                  std::to_string(k) + " is not in [0, " + std::to_string(l.size) +
                                  ") nor the ignore label " + std::to_string(ignore_label));
  const TensorT<T> logp = log_softmax_of(logits.value(), l);
  double total = 0;
  int64_t count = 0;
  for (int64_t o = 0; o < l.outer; ++o)
    for (int64_t i = 0; i < l.inner; ++i) {
      const int label = labels[o * l.inner + i];
      if (label == ignore_label) continue;
      total -= logp[(o * l.size + label) * l.inner + i];
      ++count;
    }
  TensorT<T> out = TensorT<T>::scalar(count ? static_cast<T>(total / count) : T(0));
  return make_result<T>(out, {logits}, [logp, labels, ignore_label, l, count](const TensorT<T>& g,
                                                                             GradSink<T>& sink) {
    TensorT<T> gx(logp.shape());  // ignored lanes keep a zero gradient
    if (count) {
      const T scale = static_cast<T>(g.item() / count);
      const T* pl = logp.data();
      T* px = gx.data();
      for (int64_t o = 0; o < l.outer; ++o)
        for (int64_t i = 0; i < l.inner; ++i) {
          const int label = labels[o * l.inner + i];
          if (label == ignore_label) continue;
          for (int64_t c = 0; c < l.size; ++c) {
            const int64_t k = (o * l.size + c) * l.inner + i;
            px[k] = scale * (std::exp(pl[k]) - (c == label ? T(1) : T(0)));
          }
        }
    }
    sink.add(0, gx);
  }, op);
}

template <typename T>
Var<T> soft_cross_entropy(const Var<T>& logits, const TensorT<T>& target, int axis) {
  return soft_target_loss(logits, target, axis, /*subtract_entropy=*/false, "soft_cross_entropy");
}

template <typename T>
Var<T> kl_div(const Var<T>& logits, const TensorT<T>& target, int axis) {
  return soft_target_loss(logits, target, axis, /*subtract_entropy=*/true, "kl_div");
}

template <typename T>
Var<T> bce_with_logits(const Var<T>& logits, const TensorT<T>& targets, const TensorT<T>& weights,
                       double normalizer) {
  const char* op = "bce_with_logits";
  check_defined(logits, op);
  check_same_shape(logits.shape(), targets.shape(), op, "targets");
  if (weights.defined()) check_same_shape(logits.shape(), weights.shape(), op, "weights");
  const int64_t n = logits.numel();
  const double norm = normalizer > 0 ? normalizer : static_cast<double>(n);
  const T* px = logits.value().data();
  const T* pt = targets.data();
  const T* pw = weights.defined() ? weights.data() : nullptr;
  double total = 0;
  for (int64_t i = 0; i < n; ++i) {
    const double x = px[i];
    // max(x,0) - x t + log(1 + e^-|x|): never exponentiates a positive number.
    const double l = std::max(x, 0.0) - x * pt[i] + std::log1p(std::exp(-std::abs(x)));
    total += (pw ? pw[i] : 1.0) * l;
  }
  TensorT<T> out = TensorT<T>::scalar(static_cast<T>(total / norm));
  const TensorT<T> x_saved = logits.value();
  return make_result<T>(out, {logits}, [x_saved, targets, weights, norm](const TensorT<T>& g, GradSink<T>& sink) {
    TensorT<T> gx(x_saved.shape());
    const T scale = static_cast<T>(g.item() / norm);
    const T* px = x_saved.data();
    const T* pt = targets.data();
    const T* pw = weights.defined() ? weights.data() : nullptr;
    T* pg = gx.data();
    for (int64_t i = 0; i < gx.numel(); ++i) {
      const T x = px[i];
      const T s = x >= T(0) ? T(1) / (T(1) + std::exp(-x)) : std::exp(x) / (T(1) + std::exp(x));
      pg[i] = scale * (pw ? pw[i] : T(1)) * (s - pt[i]);
    }
    sink.add(0, gx);
  }, op);
}

template <typename T>
Var<T> smooth_l1(const Var<T>& pred, const TensorT<T>& target, double sigma, const TensorT<T>& inside_w,
                 const TensorT<T>& outside_w, double normalizer) {
  const char* op = "smooth_l1";
  check_defined(pred, op);
  check_same_shape(pred.shape(), target.shape(), op, "target");
  if (inside_w.defined()) check_same_shape(pred.shape(), inside_w.shape(), op, "inside_w");
  if (outside_w.defined()) check_same_shape(pred.shape(), outside_w.shape(), op, "outside_w");
  if (!(sigma > 0)) throw std::invalid_argument(std::string(op) + ": sigma " + std::to_string(sigma) + " must be > 0");
  const double sigma2 = sigma * sigma;
  const double norm = normalizer > 0 ? normalizer : 1.0;
  const int64_t n = pred.numel();
  const T* pp = pred.value().data();
  const T* pt = target.data();
  const T* pin = inside_w.defined() ? inside_w.data() : nullptr;
  const T* pout = outside_w.defined() ? outside_w.data() : nullptr;
  // dl/dd per element, the backward's only saved tensor: sigma^2 d inside the quadratic zone, sign(d) outside.
  TensorT<T> slope(pred.shape());
  double total = 0;
  for (int64_t i = 0; i < n; ++i) {
    const double d = (pin ? pin[i] : 1.0) * (double(pp[i]) - pt[i]);
    const double ad = std::abs(d);
    double l;
    if (ad < 1.0 / sigma2) {
      l = 0.5 * sigma2 * d * d;
      slope[i] = static_cast<T>(sigma2 * d);
    } else {
      l = ad - 0.5 / sigma2;
      slope[i] = static_cast<T>(d > 0 ? 1.0 : -1.0);
    }
    total += (pout ? pout[i] : 1.0) * l;
  }
  TensorT<T> out = TensorT<T>::scalar(static_cast<T>(total / norm));
  return make_result<T>(out, {pred}, [slope, inside_w, outside_w, norm](const TensorT<T>& g, GradSink<T>& sink) {
    TensorT<T> gp(slope.shape());
    const T scale = static_cast<T>(g.item() / norm);
    const T* pin = inside_w.defined() ? inside_w.data() : nullptr;
    const T* pout = outside_w.defined() ? outside_w.data() : nullptr;
    for (int64_t i = 0; i < gp.numel(); ++i)
      gp[i] = scale * (pout ? pout[i] : T(1)) * (pin ? pin[i] : T(1)) * slope[i];
    sink.add(0, gp);
  }, op);
}

#define AFFCTX_INSTANTIATE_LOSS(T)                                                                           \
  template Var<T> softmax_cross_entropy<T>(const Var<T>&, const std::vector<int>&, int);                     \
  template Var<T> soft_cross_entropy<T>(const Var<T>&, const TensorT<T>&, int);                              \
  template Var<T> kl_div<T>(const Var<T>&, const TensorT<T>&, int);                                          \
  template Var<T> bce_with_logits<T>(const Var<T>&, const TensorT<T>&, const TensorT<T>&, double);           \
  template Var<T> smooth_l1<T>(const Var<T>&, const TensorT<T>&, double, const TensorT<T>&, const TensorT<T>&, \
                               double);
AFFCTX_INSTANTIATE_LOSS(float)
AFFCTX_INSTANTIATE_LOSS(double)

}  // namespace affctx
