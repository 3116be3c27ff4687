// Every differentiable op of the engine. Each is a template over the scalar type (float for training, double for
// gradient checks) and is instantiated for both in its .cpp file. Each op checks its shapes and throws ShapeError
// naming the op and the shapes. Forward and backward of an op sit side by side in its .cpp file; numeric kernels
// (im2col, GEMM, pooling loops) live in autograd/kernels/ and know nothing of the graph.
#pragma once

#include <cstdint>
#include <vector>

#include "core/random.h"
#include "autograd/variable.h"

namespace affctx {

template <typename T>
using Var = VariableT<T>;

// ---- elementwise, with NumPy broadcasting (ops_elementwise.cpp) ----
template <typename T> Var<T> add(const Var<T>& a, const Var<T>& b);
template <typename T> Var<T> sub(const Var<T>& a, const Var<T>& b);
template <typename T> Var<T> mul(const Var<T>& a, const Var<T>& b);
template <typename T> Var<T> div(const Var<T>& a, const Var<T>& b);
template <typename T> Var<T> add_scalar(const Var<T>& a, double s);
template <typename T> Var<T> mul_scalar(const Var<T>& a, double s);
template <typename T> Var<T> neg(const Var<T>& a);
template <typename T> Var<T> exp(const Var<T>& a);
template <typename T> Var<T> log(const Var<T>& a);
template <typename T> Var<T> sqrt(const Var<T>& a);
template <typename T> Var<T> relu(const Var<T>& a);
template <typename T> Var<T> sigmoid(const Var<T>& a);

template <typename T> Var<T> operator+(const Var<T>& a, const Var<T>& b) { return add(a, b); }
template <typename T> Var<T> operator-(const Var<T>& a, const Var<T>& b) { return sub(a, b); }
template <typename T> Var<T> operator*(const Var<T>& a, const Var<T>& b) { return mul(a, b); }
template <typename T> Var<T> operator/(const Var<T>& a, const Var<T>& b) { return div(a, b); }
template <typename T> Var<T> operator+(const Var<T>& a, double s) { return add_scalar(a, s); }
template <typename T> Var<T> operator*(const Var<T>& a, double s) { return mul_scalar(a, s); }
template <typename T> Var<T> operator-(const Var<T>& a) { return neg(a); }

// The shape both operands broadcast to (NumPy rules); throws ShapeError naming `op`.
Shape broadcast_shapes(const Shape& a, const Shape& b, const char* op);
// Sums `g` (of a broadcast shape) down to `shape`: the backward of broadcasting. Returns g itself (shared) when
// the shapes are equal.
template <typename T> TensorT<T> sum_to_shape(const TensorT<T>& g, const Shape& shape);
// Repeats `t` along its broadcast axes to `shape` (which t must broadcast to): the forward of broadcasting.
// Returns t itself (shared) when the shapes are equal.
template <typename T> TensorT<T> broadcast_to(const TensorT<T>& t, const Shape& shape);

// ---- reductions (ops_reduce.cpp) ----
// Sum or mean of all elements: shape {}.
template <typename T> Var<T> sum(const Var<T>& a);
template <typename T> Var<T> mean(const Var<T>& a);
// Along the given axes (negative allowed, each at most once; an empty list reduces nothing, as in NumPy);
// keepdim keeps them as size 1.
template <typename T> Var<T> sum(const Var<T>& a, const std::vector<int>& axes, bool keepdim = false);
template <typename T> Var<T> mean(const Var<T>& a, const std::vector<int>& axes, bool keepdim = false);

// ---- shape ops (ops_shape.cpp) ----
template <typename T> Var<T> reshape(const Var<T>& a, const Shape& shape);
// out.shape[i] = a.shape[dims[i]]
template <typename T> Var<T> permute(const Var<T>& a, const std::vector<int>& dims);
template <typename T> Var<T> transpose(const Var<T>& a, int dim0, int dim1);
// Elements start, start+step, ... < end along `axis`. Negative start/end count from the end (Python); start must
// then lie in [0, size], end is clamped to [start, size], step >= 1. The result may be empty along `axis`.
template <typename T> Var<T> slice(const Var<T>& a, int axis, int64_t start, int64_t end, int64_t step = 1);
template <typename T> Var<T> concat(const std::vector<Var<T>>& parts, int axis);
// Rows (entries along `axis`) picked by index, each in [0, size), repeats allowed; backward scatter-adds.
template <typename T> Var<T> index_select(const Var<T>& a, int axis, const std::vector<int64_t>& indices);

// ---- linear algebra (ops_matmul.cpp) ----
// a: [M, K], b: [K, N] -> [M, N]
template <typename T> Var<T> matmul(const Var<T>& a, const Var<T>& b);
// a: [B, M, K], b: [B, K, N] -> [B, M, N]
template <typename T> Var<T> bmm(const Var<T>& a, const Var<T>& b);
// x: [N, in], weight: [out, in], bias: [out] or undefined -> [N, out]
template <typename T> Var<T> linear(const Var<T>& x, const Var<T>& weight, const Var<T>& bias);

// ---- convolution and pooling (ops_conv.cpp, ops_pool.cpp) ----
struct Conv2dOptions {
  int stride_y = 1, stride_x = 1;
  int pad_y = 0, pad_x = 0;
  int dilation_y = 1, dilation_x = 1;
  int groups = 1;
  static Conv2dOptions square(int stride, int pad, int dilation = 1, int groups = 1) {
    return {stride, stride, pad, pad, dilation, dilation, groups};
  }
};
// x: [N, C_in, H, W], weight: [C_out, C_in/groups, KH, KW], bias: [C_out] or undefined -> [N, C_out, OH, OW]
template <typename T> Var<T> conv2d(const Var<T>& x, const Var<T>& weight, const Var<T>& bias,
                                    const Conv2dOptions& opt);

struct ConvTranspose2dOptions {
  int stride_y = 1, stride_x = 1;
  int pad_y = 0, pad_x = 0;
  int output_pad_y = 0, output_pad_x = 0;
  int dilation_y = 1, dilation_x = 1;
  int groups = 1;
  static ConvTranspose2dOptions square(int stride, int pad, int output_pad = 0, int groups = 1) {
    return {stride, stride, pad, pad, output_pad, output_pad, 1, 1, groups};
  }
};
// x: [N, C_in, H, W], weight: [C_in, C_out/groups, KH, KW], bias: [C_out] or undefined
//   -> [N, C_out, (H-1)*s - 2p + d*(KH-1) + output_pad + 1, ...]
template <typename T> Var<T> conv_transpose2d(const Var<T>& x, const Var<T>& weight, const Var<T>& bias,
                                              const ConvTranspose2dOptions& opt);

struct Pool2dOptions {
  int kernel_y = 2, kernel_x = 2;
  int stride_y = 2, stride_x = 2;
  int pad_y = 0, pad_x = 0;
  bool ceil_mode = false;
  static Pool2dOptions square(int kernel, int stride, int pad = 0, bool ceil_mode = false) {
    return {kernel, kernel, stride, stride, pad, pad, ceil_mode};
  }
};
// x: [N, C, H, W] -> [N, C, OH, OW]; the gradient goes to the first maximum of each window.
template <typename T> Var<T> max_pool2d(const Var<T>& x, const Pool2dOptions& opt);

// ---- activations with an axis, dropout (ops_softmax.cpp, ops_dropout.cpp) ----
template <typename T> Var<T> softmax(const Var<T>& a, int axis);
template <typename T> Var<T> log_softmax(const Var<T>& a, int axis);
// Inverted dropout: in training, zeroes each element with probability p and scales the rest by 1/(1-p);
// identity otherwise (returns `a` itself, drawing nothing from rng). p must be in [0, 1).
template <typename T> Var<T> dropout(const Var<T>& a, double p, bool training, Rng& rng);

// ---- losses (ops_loss.cpp); each returns a scalar (shape {}) ----
// Gradients flow to the logits / predictions only: targets, labels and weights are constants. A label out of
// range or a negative / non-finite soft target throws std::invalid_argument naming the op and the position.
// logits: [N, C] or [N, C, H, W] (any [N, C, ...]); labels: one per element of logits without the class axis
// (N or N*H*W, in row-major order), each in [0, C) or == ignore_label. Mean over the non-ignored elements (0 when
// all ignored, with a zero gradient).
template <typename T> Var<T> softmax_cross_entropy(const Var<T>& logits, const std::vector<int>& labels,
                                                   int ignore_label = -1);
// Cross-entropy to a target distribution along `axis` (target: same shape as logits, each slice sums to 1, or
// to 0 for an ignored element): -sum target * log_softmax(logits), mean over elements whose target sums > 0
// (0 when none does).
template <typename T> Var<T> soft_cross_entropy(const Var<T>& logits, const TensorT<T>& target, int axis = 1);
// KL(target || softmax(logits)) = soft_cross_entropy - entropy(target), same normalisation.
template <typename T> Var<T> kl_div(const Var<T>& logits, const TensorT<T>& target, int axis = 1);
// Binary cross-entropy with logits, stable form max(x,0) - x*t + log(1+exp(-|x|)), times per-element weights
// (undefined = 1; same shape as logits), summed and divided by `normalizer` (<= 0 means the number of elements).
template <typename T> Var<T> bce_with_logits(const Var<T>& logits, const TensorT<T>& targets,
                                             const TensorT<T>& weights = TensorT<T>(), double normalizer = 0);
// Fast R-CNN smooth-L1: d = inside_w * (pred - target); l = 0.5 (sigma d)^2 if |d| < 1/sigma^2 else
// |d| - 0.5/sigma^2; sum(outside_w * l) / normalizer (<= 0 means 1). Undefined weights are 1; defined ones
// have pred's shape. sigma must be > 0.
template <typename T> Var<T> smooth_l1(const Var<T>& pred, const TensorT<T>& target, double sigma,
                                       const TensorT<T>& inside_w = TensorT<T>(),
                                       const TensorT<T>& outside_w = TensorT<T>(), double normalizer = 1);

}  // namespace affctx
