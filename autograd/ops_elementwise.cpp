// Elementwise ops with NumPy broadcasting, and the two tensor-level halves of broadcasting: broadcast_to (the
// forward) and sum_to_shape (the backward).
//
// Every binary op runs through broadcast_apply, which picks one of three loops:
//   same shape            flat loop over n elements;
//   one operand a block   the other operand is [O, M, I] and the block is [M] (a [C] bias on [N, C], a
//                         [1, C, 1, 1] bias on [N, C, H, W], a scalar with M = 1) — the hot case on feature maps;
//   anything else         row by row over the output's last axis with per-axis strides (0 on broadcast axes).
#include <algorithm>
#include <cmath>

#include "autograd/op_checks.h"
#include "autograd/ops.h"
#include "autograd/parallel.h"
#include "autograd/reduce_kernel.h"

namespace affctx {
namespace {

// `shape` padded with leading 1s to `rank` (NumPy aligns shapes at their last axis).
Shape align_rank(const Shape& shape, size_t rank) {
  Shape out(rank - shape.size(), 1);
  out.insert(out.end(), shape.begin(), shape.end());
  return out;
}

// An operand whose aligned shape is 1 outside axes [first, last] and equals the output on them: the output is
// [outer, mid, inner] and the operand is [mid].
struct Block {
  bool ok = false;
  int64_t outer = 1, mid = 1, inner = 1;
};

Block find_block(const Shape& operand, const Shape& out) {
  const Shape s = align_rank(operand, out.size());
  const int rank = static_cast<int>(out.size());
  int first = -1, last = -1;
  for (int d = 0; d < rank; ++d) {
    if (s[d] != 1) {
      if (first < 0) first = d;
      last = d;
    }
  }
  Block block;
  block.ok = true;
  if (first < 0) {  // all ones: a scalar-like operand
    block.outer = shape_numel(out);
    return block;
  }
  for (int d = first; d <= last; ++d) {
    if (s[d] != out[d]) return Block{};
  }
  for (int d = 0; d < first; ++d) block.outer *= out[d];
  for (int d = first; d <= last; ++d) block.mid *= out[d];
  for (int d = last + 1; d < rank; ++d) block.inner *= out[d];
  return block;
}

// Row-major strides of `operand` seen through the output's axes: 0 where the operand is broadcast.
std::vector<int64_t> broadcast_strides(const Shape& operand, const Shape& out) {
  const Shape s = align_rank(operand, out.size());
  std::vector<int64_t> strides(out.size(), 0);
  int64_t stride = 1;
  for (int d = static_cast<int>(out.size()) - 1; d >= 0; --d) {
    strides[d] = s[d] == 1 ? 0 : stride;
    stride *= s[d];
  }
  return strides;
}

// The output and both operands with adjacent axes merged wherever neither operand changes between broadcast and
// not: [N, C, H, W] against [N, 1, H, W] becomes [N, C, H*W] against [N, 1, H*W], so the innermost loop runs
// over whole contiguous planes instead of single rows. Axes of size 1 in the output are dropped.
struct Collapsed {
  Shape out, a, b;
};

Collapsed collapse_axes(const Shape& out, const Shape& a_shape, const Shape& b_shape) {
  const Shape a = align_rank(a_shape, out.size()), b = align_rank(b_shape, out.size());
  Collapsed c;
  for (size_t d = 0; d < out.size(); ++d) {
    if (out[d] == 1) continue;
    const bool mergeable = !c.out.empty() && ((a[d] == 1) == (c.a.back() == 1)) && ((b[d] == 1) == (c.b.back() == 1));
    if (mergeable) {
      c.out.back() *= out[d];
      c.a.back() *= a[d];
      c.b.back() *= b[d];
    } else {
      c.out.push_back(out[d]);
      c.a.push_back(a[d]);
      c.b.push_back(b[d]);
    }
  }
  if (c.out.empty()) c.out = c.a = c.b = Shape{1};
  return c;
}

// full, out: [outer, mid, inner]; small: [mid] -> out = f(full, small broadcast).
template <typename T, typename F>
void apply_block(const T* full, const T* small, T* out, const Block& blk, F f) {
  const int64_t outer = blk.outer, mid = blk.mid, inner = blk.inner;
  const int64_t n = outer * mid * inner;
  if (inner == 1) {
    // [outer, mid] against [mid]: a vectorisable loop over mid (a spatial mask [1, H*W] over [C, H*W]).
#pragma omp parallel for if (n >= kParallelMinElements)
    for (int64_t o = 0; o < outer; ++o)
      for (int64_t m = 0; m < mid; ++m) out[o * mid + m] = f(full[o * mid + m], small[m]);
    return;
  }
  // One value of `small` per row of `inner` (a channel bias [C] over [N, C, H*W]).
  const int64_t rows = outer * mid;
#pragma omp parallel for if (n >= kParallelMinElements)
  for (int64_t r = 0; r < rows; ++r) {
    const T v = small[r % mid];
    for (int64_t i = 0; i < inner; ++i) out[r * inner + i] = f(full[r * inner + i], v);
  }
}

// out[i] = f(a[broadcast i], b[broadcast i]) for every i of out_shape (the shape a and b broadcast to).
template <typename T, typename F>
void broadcast_apply(const TensorT<T>& a, const TensorT<T>& b, TensorT<T>& out, F f) {
  const T* pa = a.data();
  const T* pb = b.data();
  T* po = out.data();
  const int64_t n = out.numel();
  const Shape& os = out.shape();
  if (a.shape() == b.shape()) {
#pragma omp parallel for if (n >= kParallelMinElements)
    for (int64_t i = 0; i < n; ++i) po[i] = f(pa[i], pb[i]);
    return;
  }
  if (a.shape() == os) {
    const Block blk = find_block(b.shape(), os);
    if (blk.ok) {
      apply_block(pa, pb, po, blk, [f](T full, T small) { return f(full, small); });
      return;
    }
  }
  if (b.shape() == os) {
    const Block blk = find_block(a.shape(), os);
    if (blk.ok) {
      apply_block(pb, pa, po, blk, [f](T full, T small) { return f(small, full); });
      return;
    }
  }
  // General case: one row of the collapsed output's last axis at a time; each row finds its operand offsets
  // from its index.
  if (n == 0) return;
  const Collapsed cl = collapse_axes(os, a.shape(), b.shape());
  const Shape& cs = cl.out;
  const int rank = static_cast<int>(cs.size());
  const std::vector<int64_t> sa = broadcast_strides(cl.a, cs);
  const std::vector<int64_t> sb = broadcast_strides(cl.b, cs);
  const int64_t cols = cs[rank - 1];
  const int64_t rows = n / cols;
  const int64_t sa_col = sa[rank - 1], sb_col = sb[rank - 1];
#pragma omp parallel for if (n >= kParallelMinElements)
  for (int64_t r = 0; r < rows; ++r) {
    int64_t rest = r, off_a = 0, off_b = 0;
    for (int d = rank - 2; d >= 0; --d) {
      const int64_t idx = rest % cs[d];
      rest /= cs[d];
      off_a += idx * sa[d];
      off_b += idx * sb[d];
    }
    T* row = po + r * cols;
    for (int64_t c = 0; c < cols; ++c) row[c] = f(pa[off_a + c * sa_col], pb[off_b + c * sb_col]);
  }
}

template <typename T, typename F>
TensorT<T> broadcast_binary(const TensorT<T>& a, const TensorT<T>& b, const char* op, F f) {
  TensorT<T> out(broadcast_shapes(a.shape(), b.shape(), op));
  broadcast_apply(a, b, out, f);
  return out;
}

// out[i] = f(x[i]).
template <typename T, typename F>
TensorT<T> map_unary(const TensorT<T>& x, F f) {
  TensorT<T> out(x.shape());
  const T* px = x.data();
  T* po = out.data();
  const int64_t n = x.numel();
#pragma omp parallel for if (n >= kParallelMinElements)
  for (int64_t i = 0; i < n; ++i) po[i] = f(px[i]);
  return out;
}

// out[i] = f(x[i], y[i]) for tensors of one shape (the backward of a unary op: f(grad, saved)).
template <typename T, typename F>
TensorT<T> map_binary(const TensorT<T>& x, const TensorT<T>& y, F f) {
  TensorT<T> out(x.shape());
  const T* px = x.data();
  const T* py = y.data();
  T* po = out.data();
  const int64_t n = x.numel();
#pragma omp parallel for if (n >= kParallelMinElements)
  for (int64_t i = 0; i < n; ++i) po[i] = f(px[i], py[i]);
  return out;
}

}  // namespace

Shape broadcast_shapes(const Shape& a, const Shape& b, const char* op) {
  if (a == b) return a;
  const size_t rank = std::max(a.size(), b.size());
  const Shape sa = align_rank(a, rank), sb = align_rank(b, rank);
  Shape out(rank);
  for (size_t d = 0; d < rank; ++d) {
    check_shape(sa[d] == sb[d] || sa[d] == 1 || sb[d] == 1, op,
                "shapes " + shape_str(a) + " and " + shape_str(b) + " do not broadcast");
    out[d] = sa[d] == 1 ? sb[d] : sa[d];
  }
  return out;
}

template <typename T>
TensorT<T> broadcast_to(const TensorT<T>& t, const Shape& shape) {
  if (t.shape() == shape) return t;
  check_shape(broadcast_shapes(t.shape(), shape, "broadcast_to") == shape, "broadcast_to",
              "cannot broadcast " + shape_str(t.shape()) + " to " + shape_str(shape));
  TensorT<T> out(shape);
  // Broadcasting against the output itself reuses the block and strided loops; only t's value is read.
  broadcast_apply(out, t, out, [](T, T v) { return v; });
  return out;
}

template <typename T>
TensorT<T> sum_to_shape(const TensorT<T>& g, const Shape& shape) {
  if (g.shape() == shape) return g;
  const Shape& gs = g.shape();
  check_shape(shape.size() <= gs.size() && broadcast_shapes(shape, gs, "sum_to_shape") == gs, "sum_to_shape",
              "cannot sum " + shape_str(gs) + " down to " + shape_str(shape));
  TensorT<T> out(shape);
  const T* pg = g.data();
  T* po = out.data();
  const Block blk = find_block(shape, gs);
  if (blk.ok) {
    const int64_t outer = blk.outer, mid = blk.mid, inner = blk.inner;
    if (inner == 1) {
      // [outer, mid] -> [mid]: sweep rows in memory order so the inner loop vectorises.
      std::vector<double> acc(mid, 0.0);
      for (int64_t o = 0; o < outer; ++o)
        for (int64_t m = 0; m < mid; ++m) acc[m] += pg[o * mid + m];
      for (int64_t m = 0; m < mid; ++m) po[m] = static_cast<T>(acc[m]);
    } else {
      // [outer, mid, inner] -> [mid]: each thread owns whole output entries, so no two threads add to one.
#pragma omp parallel for if (g.numel() >= kParallelMinElements)
      for (int64_t m = 0; m < mid; ++m) {
        double acc = 0;
        for (int64_t o = 0; o < outer; ++o) acc += kernels::sum_contiguous(pg + (o * mid + m) * inner, inner);
        po[m] = static_cast<T>(acc);
      }
    }
    return out;
  }
  // General case: scatter-add each row of g into the entries it broadcast from (serial: rows collide).
  if (g.numel() == 0) return out;
  const Collapsed cl = collapse_axes(gs, shape, shape);
  const Shape& cs = cl.out;
  const int rank = static_cast<int>(cs.size());
  const std::vector<int64_t> so = broadcast_strides(cl.a, cs);
  const int64_t cols = cs[rank - 1];
  const int64_t rows = g.numel() / cols;
  const int64_t so_col = so[rank - 1];
  std::vector<double> acc(out.numel(), 0.0);
  for (int64_t r = 0; r < rows; ++r) {
    int64_t rest = r, off = 0;
    for (int d = rank - 2; d >= 0; --d) {
      off += (rest % cs[d]) * so[d];
      rest /= cs[d];
    }
    const T* row = pg + r * cols;
    for (int64_t c = 0; c < cols; ++c) acc[off + c * so_col] += row[c];
  }
  for (int64_t i = 0; i < out.numel(); ++i) po[i] = static_cast<T>(acc[i]);
  return out;
}

// ---- binary ops ----

template <typename T>
Var<T> add(const Var<T>& a, const Var<T>& b) {
  check_defined(a, "add", 0);
  check_defined(b, "add", 1);
  TensorT<T> out = broadcast_binary(a.value(), b.value(), "add", [](T x, T y) { return x + y; });
  const Shape sa = a.shape(), sb = b.shape();
  return make_result<T>(out, {a, b}, [sa, sb](const TensorT<T>& g, GradSink<T>& sink) {
    if (sink.needs(0)) sink.add(0, sum_to_shape(g, sa));
    if (sink.needs(1)) sink.add(1, sum_to_shape(g, sb));
  }, "add");
}

template <typename T>
Var<T> sub(const Var<T>& a, const Var<T>& b) {
  check_defined(a, "sub", 0);
  check_defined(b, "sub", 1);
  TensorT<T> out = broadcast_binary(a.value(), b.value(), "sub", [](T x, T y) { return x - y; });
  const Shape sa = a.shape(), sb = b.shape();
  return make_result<T>(out, {a, b}, [sa, sb](const TensorT<T>& g, GradSink<T>& sink) {
    if (sink.needs(0)) sink.add(0, sum_to_shape(g, sa));
    if (sink.needs(1)) sink.add(1, sum_to_shape(map_unary(g, [](T v) { return -v; }), sb));
  }, "sub");
}

template <typename T>
Var<T> mul(const Var<T>& a, const Var<T>& b) {
  check_defined(a, "mul", 0);
  check_defined(b, "mul", 1);
  TensorT<T> out = broadcast_binary(a.value(), b.value(), "mul", [](T x, T y) { return x * y; });
  // d(ab)/da = b and d(ab)/db = a: keep each factor only when the other side needs its gradient.
  const TensorT<T> av = b.requires_grad() ? a.value() : TensorT<T>();
  const TensorT<T> bv = a.requires_grad() ? b.value() : TensorT<T>();
  const Shape sa = a.shape(), sb = b.shape();
  return make_result<T>(out, {a, b}, [av, bv, sa, sb](const TensorT<T>& g, GradSink<T>& sink) {
    auto times = [](T x, T y) { return x * y; };
    if (sink.needs(0)) sink.add(0, sum_to_shape(broadcast_binary(g, bv, "mul", times), sa));
    if (sink.needs(1)) sink.add(1, sum_to_shape(broadcast_binary(g, av, "mul", times), sb));
  }, "mul");
}

template <typename T>
Var<T> div(const Var<T>& a, const Var<T>& b) {
  check_defined(a, "div", 0);
  check_defined(b, "div", 1);
  TensorT<T> out = broadcast_binary(a.value(), b.value(), "div", [](T x, T y) { return x / y; });
  // d(a/b)/da = 1/b, d(a/b)/db = -(a/b)/b: the quotient is saved as a raw tensor, not as the output variable.
  const TensorT<T> bv = b.value();
  const TensorT<T> quotient = b.requires_grad() ? out : TensorT<T>();
  const Shape sa = a.shape(), sb = b.shape();
  return make_result<T>(out, {a, b}, [bv, quotient, sa, sb](const TensorT<T>& g, GradSink<T>& sink) {
    if (sink.needs(0)) sink.add(0, sum_to_shape(broadcast_binary(g, bv, "div", [](T x, T y) { return x / y; }), sa));
    if (sink.needs(1)) {
      TensorT<T> gq = map_binary(g, quotient, [](T x, T q) { return -x * q; });
      sink.add(1, sum_to_shape(broadcast_binary(gq, bv, "div", [](T x, T y) { return x / y; }), sb));
    }
  }, "div");
}

// ---- unary ops ----

template <typename T>
Var<T> add_scalar(const Var<T>& a, double s) {
  check_defined(a, "add_scalar");
  const T c = static_cast<T>(s);
  TensorT<T> out = map_unary(a.value(), [c](T x) { return x + c; });
  return make_result<T>(out, {a}, [](const TensorT<T>& g, GradSink<T>& sink) { sink.add(0, g); }, "add_scalar");
}

template <typename T>
Var<T> mul_scalar(const Var<T>& a, double s) {
  check_defined(a, "mul_scalar");
  const T c = static_cast<T>(s);
  TensorT<T> out = map_unary(a.value(), [c](T x) { return x * c; });
  return make_result<T>(out, {a}, [c](const TensorT<T>& g, GradSink<T>& sink) {
    sink.add(0, map_unary(g, [c](T v) { return v * c; }));
  }, "mul_scalar");
}

template <typename T>
Var<T> neg(const Var<T>& a) {
  check_defined(a, "neg");
  TensorT<T> out = map_unary(a.value(), [](T x) { return -x; });
  return make_result<T>(out, {a}, [](const TensorT<T>& g, GradSink<T>& sink) {
    sink.add(0, map_unary(g, [](T v) { return -v; }));
  }, "neg");
}

template <typename T>
Var<T> exp(const Var<T>& a) {
  check_defined(a, "exp");
  TensorT<T> out = map_unary(a.value(), [](T x) { return std::exp(x); });
  const TensorT<T> y = out;  // d exp(x) = exp(x)
  return make_result<T>(out, {a}, [y](const TensorT<T>& g, GradSink<T>& sink) {
    sink.add(0, map_binary(g, y, [](T v, T e) { return v * e; }));
  }, "exp");
}

template <typename T>
Var<T> log(const Var<T>& a) {
  check_defined(a, "log");
  TensorT<T> out = map_unary(a.value(), [](T x) { return std::log(x); });
  const TensorT<T> x = a.value();
  return make_result<T>(out, {a}, [x](const TensorT<T>& g, GradSink<T>& sink) {
    sink.add(0, map_binary(g, x, [](T v, T xv) { return v / xv; }));
  }, "log");
}

template <typename T>
Var<T> sqrt(const Var<T>& a) {
  check_defined(a, "sqrt");
  TensorT<T> out = map_unary(a.value(), [](T x) { return std::sqrt(x); });
  const TensorT<T> y = out;  // d sqrt(x) = 1 / (2 sqrt(x))
  return make_result<T>(out, {a}, [y](const TensorT<T>& g, GradSink<T>& sink) {
    sink.add(0, map_binary(g, y, [](T v, T r) { return v / (T(2) * r); }));
  }, "sqrt");
}

template <typename T>
Var<T> relu(const Var<T>& a) {
  check_defined(a, "relu");
  TensorT<T> out = map_unary(a.value(), [](T x) { return x > T(0) ? x : T(0); });
  // The output is positive exactly where the input is, so it doubles as the mask without keeping the input.
  const TensorT<T> y = out;
  return make_result<T>(out, {a}, [y](const TensorT<T>& g, GradSink<T>& sink) {
    sink.add(0, map_binary(g, y, [](T v, T r) { return r > T(0) ? v : T(0); }));
  }, "relu");
}

template <typename T>
Var<T> sigmoid(const Var<T>& a) {
  check_defined(a, "sigmoid");
  // Two branches so that exp never overflows: 1/(1+e^-x) for x >= 0, e^x/(1+e^x) otherwise.
  TensorT<T> out = map_unary(a.value(), [](T x) {
    if (x >= T(0)) return T(1) / (T(1) + std::exp(-x));
    const T e = std::exp(x);
    return e / (T(1) + e);
  });
  const TensorT<T> y = out;  // d sigmoid = s (1 - s)
  return make_result<T>(out, {a}, [y](const TensorT<T>& g, GradSink<T>& sink) {
    sink.add(0, map_binary(g, y, [](T v, T s) { return v * s * (T(1) - s); }));
  }, "sigmoid");
}

#define AFFCTX_INSTANTIATE_ELEMENTWISE(T)                          \
  template TensorT<T> broadcast_to<T>(const TensorT<T>&, const Shape&); \
  template TensorT<T> sum_to_shape<T>(const TensorT<T>&, const Shape&); \
  template Var<T> add<T>(const Var<T>&, const Var<T>&);            \
  template Var<T> sub<T>(const Var<T>&, const Var<T>&);            \
  template Var<T> mul<T>(const Var<T>&, const Var<T>&);            \
  template Var<T> div<T>(const Var<T>&, const Var<T>&);            \
  template Var<T> add_scalar<T>(const Var<T>&, double);            \
  template Var<T> mul_scalar<T>(const Var<T>&, double);            \
  template Var<T> neg<T>(const Var<T>&);                           \
  template Var<T> exp<T>(const Var<T>&);                           \
  template Var<T> log<T>(const Var<T>&);                           \
  template Var<T> sqrt<T>(const Var<T>&);                          \
  template Var<T> relu<T>(const Var<T>&);                          \
  template Var<T> sigmoid<T>(const Var<T>&);
AFFCTX_INSTANTIATE_ELEMENTWISE(float)
AFFCTX_INSTANTIATE_ELEMENTWISE(double)

}  // namespace affctx
