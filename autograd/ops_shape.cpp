// Ops that move elements without computing on them. Along an axis, a tensor is seen as [outer, size, inner]
// (the axes before it, the axis, the axes after it), which is how slice, concat and index_select copy rows.
#include <algorithm>
#include <cstring>
#include <numeric>

#include "autograd/op_checks.h"
#include "autograd/ops.h"
#include "autograd/parallel.h"

namespace affctx {
namespace {

// x: [s_0, ..., s_{r-1}] -> out: [s_dims[0], ..., s_dims[r-1]]; dims is a permutation of 0..r-1.
template <typename T>
TensorT<T> permute_tensor(const TensorT<T>& x, const std::vector<int>& dims) {
  const Shape& xs = x.shape();
  const int rank = x.dim();
  std::vector<int64_t> x_strides(rank, 1);
  for (int d = rank - 2; d >= 0; --d) x_strides[d] = x_strides[d + 1] * xs[d + 1];
  Shape os(rank);
  std::vector<int64_t> stride_in(rank);  // input stride of each output axis
  for (int i = 0; i < rank; ++i) {
    os[i] = xs[dims[i]];
    stride_in[i] = x_strides[dims[i]];
  }
  TensorT<T> out(os);
  const int64_t n = out.numel();
  if (n == 0) return out;
  if (rank == 0) {
    out[0] = x[0];
    return out;
  }
  const int64_t cols = os[rank - 1], rows = n / cols, col_stride = stride_in[rank - 1];
  const T* px = x.data();
  T* po = out.data();
#pragma omp parallel for if (n >= kParallelMinElements)
  for (int64_t r = 0; r < rows; ++r) {
    int64_t rest = r, off = 0;
    for (int d = rank - 2; d >= 0; --d) {
      off += (rest % os[d]) * stride_in[d];
      rest /= os[d];
    }
    T* row = po + r * cols;
    for (int64_t c = 0; c < cols; ++c) row[c] = px[off + c * col_stride];
  }
  return out;
}

// Copies rows [outer, rows_src, inner] at src_row0 of each outer block into dst at dst_row0 (rows_dst per block).
template <typename T>
void copy_rows(const T* src, int64_t rows_src, int64_t src_row0, T* dst, int64_t rows_dst, int64_t dst_row0,
               int64_t outer, int64_t count, int64_t inner) {
  for (int64_t o = 0; o < outer; ++o)
    std::memcpy(dst + (o * rows_dst + dst_row0) * inner, src + (o * rows_src + src_row0) * inner,
                sizeof(T) * count * inner);
}

}  // namespace

template <typename T>
Var<T> reshape(const Var<T>& a, const Shape& shape) {
  check_defined(a, "reshape");
  TensorT<T> out = a.value().reshape(shape);  // a view: no copy
  const Shape in_shape = a.shape();
  return make_result<T>(out, {a}, [in_shape](const TensorT<T>& g, GradSink<T>& sink) {
    sink.add(0, g.reshape(in_shape));
  }, "reshape");
}

template <typename T>
Var<T> permute(const Var<T>& a, const std::vector<int>& dims) {
  check_defined(a, "permute");
  const int rank = a.dim();
  check_shape(static_cast<int>(dims.size()) == rank, "permute",
              std::to_string(dims.size()) + " dims for a tensor of shape " + shape_str(a.shape()));
  std::vector<int> perm(rank), inverse(rank, -1);
  for (int i = 0; i < rank; ++i) {
    perm[i] = normalize_axis(dims[i], rank, "permute");
    check_shape(inverse[perm[i]] < 0, "permute",
                "dims repeat axis " + std::to_string(dims[i]) + " for shape " + shape_str(a.shape()));
    inverse[perm[i]] = i;
  }
  TensorT<T> out = permute_tensor(a.value(), perm);
  return make_result<T>(out, {a}, [inverse](const TensorT<T>& g, GradSink<T>& sink) {
    sink.add(0, permute_tensor(g, inverse));
  }, "permute");
}

template <typename T>
Var<T> transpose(const Var<T>& a, int dim0, int dim1) {
  check_defined(a, "transpose");
  const int rank = a.dim();
  std::vector<int> dims(rank);
  std::iota(dims.begin(), dims.end(), 0);
  std::swap(dims[normalize_axis(dim0, rank, "transpose")], dims[normalize_axis(dim1, rank, "transpose")]);
  return permute(a, dims);
}

template <typename T>
Var<T> slice(const Var<T>& a, int axis, int64_t start, int64_t end, int64_t step) {
  check_defined(a, "slice");
  const int ax = normalize_axis(axis, a.dim(), "slice");
  const Shape in_shape = a.shape();
  const AxisView v = axis_view(in_shape, ax);
  check_shape(step >= 1, "slice", "step " + std::to_string(step) + " must be >= 1");
  if (start < 0) start += v.size;
  if (end < 0) end += v.size;
  check_shape(start >= 0 && start <= v.size, "slice",
              "start " + std::to_string(start) + " out of range for axis " + std::to_string(axis) + " of " +
                  shape_str(in_shape));
  end = std::clamp<int64_t>(end, start, v.size);
  const int64_t count = (end - start + step - 1) / step;
  Shape out_shape = in_shape;
  out_shape[ax] = count;
  TensorT<T> out(out_shape);
  const T* px = a.value().data();
  T* po = out.data();
  for (int64_t o = 0; o < v.outer; ++o)
    for (int64_t k = 0; k < count; ++k)
      std::memcpy(po + (o * count + k) * v.inner, px + (o * v.size + start + k * step) * v.inner,
                  sizeof(T) * v.inner);
  return make_result<T>(out, {a}, [in_shape, v, start, step, count](const TensorT<T>& g, GradSink<T>& sink) {
    TensorT<T> gx(in_shape);
    const T* pg = g.data();
    T* pgx = gx.data();
    for (int64_t o = 0; o < v.outer; ++o)
      for (int64_t k = 0; k < count; ++k)
        std::memcpy(pgx + (o * v.size + start + k * step) * v.inner, pg + (o * count + k) * v.inner,
                    sizeof(T) * v.inner);
    sink.add(0, gx);
  }, "slice");
}

template <typename T>
Var<T> concat(const std::vector<Var<T>>& parts, int axis) {
  check_shape(!parts.empty(), "concat", "no tensors to concatenate");
  for (size_t i = 0; i < parts.size(); ++i) check_defined(parts[i], "concat", static_cast<int>(i));
  const Shape& first = parts[0].shape();
  const int ax = normalize_axis(axis, static_cast<int>(first.size()), "concat");
  std::vector<int64_t> sizes;
  int64_t total = 0;
  for (const auto& p : parts) {
    bool same = p.dim() == static_cast<int>(first.size());
    for (size_t d = 0; same && d < first.size(); ++d) same = static_cast<int>(d) == ax || p.shape()[d] == first[d];
    check_shape(same, "concat",
                "shape " + shape_str(p.shape()) + " does not match " + shape_str(first) + " outside axis " +
                    std::to_string(axis));
    sizes.push_back(p.shape()[ax]);
    total += sizes.back();
  }
  Shape out_shape = first;
  out_shape[ax] = total;
  const AxisView v = axis_view(out_shape, ax);
  TensorT<T> out(out_shape);
  int64_t row0 = 0;
  for (size_t i = 0; i < parts.size(); ++i) {
    copy_rows(parts[i].value().data(), sizes[i], 0, out.data(), total, row0, v.outer, sizes[i], v.inner);
    row0 += sizes[i];
  }
  std::vector<Shape> part_shapes;
  for (const auto& p : parts) part_shapes.push_back(p.shape());
  return make_result<T>(out, parts, [part_shapes, sizes, total, v](const TensorT<T>& g, GradSink<T>& sink) {
    int64_t r0 = 0;
    for (size_t i = 0; i < sizes.size(); ++i) {
      if (sink.needs(i)) {
        TensorT<T> gi(part_shapes[i]);
        copy_rows(g.data(), total, r0, gi.data(), sizes[i], 0, v.outer, sizes[i], v.inner);
        sink.add(i, gi);
      }
      r0 += sizes[i];
    }
  }, "concat");
}

template <typename T>
Var<T> index_select(const Var<T>& a, int axis, const std::vector<int64_t>& indices) {
  check_defined(a, "index_select");
  const int ax = normalize_axis(axis, a.dim(), "index_select");
  const Shape in_shape = a.shape();
  const AxisView v = axis_view(in_shape, ax);
  for (size_t k = 0; k < indices.size(); ++k)
    check_shape(indices[k] >= 0 && indices[k] < v.size, "index_select",
                "index " + std::to_string(indices[k]) + " (position " + std::to_string(k) +
                    ") out of range for axis " + std::to_string(axis) + " of " + shape_str(in_shape));
  const int64_t count = static_cast<int64_t>(indices.size());
  Shape out_shape = in_shape;
  out_shape[ax] = count;
  TensorT<T> out(out_shape);
  const T* px = a.value().data();
  T* po = out.data();
  for (int64_t o = 0; o < v.outer; ++o)
    for (int64_t k = 0; k < count; ++k)
      std::memcpy(po + (o * count + k) * v.inner, px + (o * v.size + indices[k]) * v.inner, sizeof(T) * v.inner);
  return make_result<T>(out, {a}, [in_shape, v, indices](const TensorT<T>& g, GradSink<T>& sink) {
    // Repeated indices add up; outer blocks never overlap, so they can be split across threads.
    TensorT<T> gx(in_shape);
    const T* pg = g.data();
    T* pgx = gx.data();
    const int64_t count = static_cast<int64_t>(indices.size());
#pragma omp parallel for if (g.numel() >= kParallelMinElements)
    for (int64_t o = 0; o < v.outer; ++o)
      for (int64_t k = 0; k < count; ++k) {
        T* dst = pgx + (o * v.size + indices[k]) * v.inner;
        const T* src = pg + (o * count + k) * v.inner;
        for (int64_t i = 0; i < v.inner; ++i) dst[i] += src[i];
      }
    sink.add(0, gx);
  }, "index_select");
}

#define AFFCTX_INSTANTIATE_SHAPE(T)                                                      \
  template Var<T> reshape<T>(const Var<T>&, const Shape&);                               \
  template Var<T> permute<T>(const Var<T>&, const std::vector<int>&);                    \
  template Var<T> transpose<T>(const Var<T>&, int, int);                                 \
  template Var<T> slice<T>(const Var<T>&, int, int64_t, int64_t, int64_t);               \
  template Var<T> concat<T>(const std::vector<Var<T>>&, int);                            \
  template Var<T> index_select<T>(const Var<T>&, int, const std::vector<int64_t>&);
AFFCTX_INSTANTIATE_SHAPE(float)
AFFCTX_INSTANTIATE_SHAPE(double)

}  // namespace affctx
