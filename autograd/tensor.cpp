#include "autograd/tensor.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>

namespace affctx {
namespace {

constexpr size_t kAlignment = 64;
std::atomic<int64_t> g_live_bytes{0};

template <typename T>
std::shared_ptr<T> allocate(int64_t count) {
  // aligned_alloc needs a size that is a multiple of the alignment; round up and never ask for 0 bytes.
  size_t bytes = std::max<size_t>(1, static_cast<size_t>(count)) * sizeof(T);
  bytes = (bytes + kAlignment - 1) / kAlignment * kAlignment;
  void* p = std::aligned_alloc(kAlignment, bytes);
  if (!p) throw std::bad_alloc();
  g_live_bytes += static_cast<int64_t>(bytes);
  return std::shared_ptr<T>(static_cast<T*>(p), [bytes](T* q) {
    std::free(q);
    g_live_bytes -= static_cast<int64_t>(bytes);
  });
}

}  // namespace

int64_t tensor_live_bytes() { return g_live_bytes.load(); }

template <typename T>
TensorT<T>::TensorT(const Shape& shape) : TensorT(shape, T(0)) {}

template <typename T>
TensorT<T>::TensorT(const Shape& shape, T fill_value)
    : storage_(allocate<T>(shape_numel(shape))), shape_(shape), numel_(shape_numel(shape)) {
  fill(fill_value);
}

template <typename T>
TensorT<T> TensorT<T>::from_data(const Shape& shape, const T* src, int64_t count) {
  check_shape(shape_numel(shape) == count, "Tensor::from_data",
              "shape " + shape_str(shape) + " needs " + std::to_string(shape_numel(shape)) + " values, got " +
                  std::to_string(count));
  TensorT out;
  out.storage_ = allocate<T>(count);
  out.shape_ = shape;
  out.numel_ = count;
  if (count) std::memcpy(out.data(), src, sizeof(T) * count);
  return out;
}

template <typename T>
int64_t TensorT<T>::size(int axis) const {
  return shape_[normalize_axis(axis, dim(), "Tensor::size")];
}

template <typename T>
T TensorT<T>::item() const {
  check_shape(numel_ == 1, "Tensor::item", "tensor of shape " + shape_str(shape_) + " has more than one value");
  return storage_.get()[0];
}

template <typename T>
TensorT<T> TensorT<T>::reshape(Shape shape) const {
  int infer = -1;
  int64_t known = 1;
  for (size_t i = 0; i < shape.size(); ++i) {
    if (shape[i] == -1) {
      check_shape(infer < 0, "reshape", "more than one -1 in " + shape_str(shape));
      infer = static_cast<int>(i);
    } else {
      known *= shape[i];
    }
  }
  if (infer >= 0) {
    check_shape(known > 0 && numel_ % known == 0, "reshape",
                "cannot infer -1 reshaping " + shape_str(shape_) + " to " + shape_str(shape));
    shape[infer] = numel_ / known;
  }
  check_shape(shape_numel(shape) == numel_, "reshape",
              "cannot reshape " + shape_str(shape_) + " to " + shape_str(shape));
  TensorT out = *this;
  out.shape_ = std::move(shape);
  return out;
}

template <typename T>
TensorT<T> TensorT<T>::clone() const {
  if (!defined()) return TensorT();
  return from_data(shape_, data(), numel_);
}

template <typename T>
void TensorT<T>::fill(T value) {
  std::fill(storage_.get(), storage_.get() + numel_, value);
}

template <typename T>
void TensorT<T>::add_(const TensorT& other) {
  check_shape(shape_ == other.shape_, "Tensor::add_",
              "shapes " + shape_str(shape_) + " and " + shape_str(other.shape_) + " differ");
  T* dst = data();
  const T* src = other.data();
  for (int64_t i = 0; i < numel_; ++i) dst[i] += src[i];
}

template class TensorT<float>;
template class TensorT<double>;

}  // namespace affctx
