// TensorT<T>: a dense, contiguous, row-major array of T (float for training, double for gradient checks).
// Images are NCHW. Storage is 64-byte aligned and shared between handles: copying a TensorT copies the handle,
// clone() copies the data, reshape() returns a view of the same storage with a new shape. An empty (default)
// tensor has no storage and defined() == false; it stands for "no gradient yet" and "no bias".
#pragma once

#include <cstring>
#include <memory>
#include <type_traits>

#include "autograd/shape.h"

namespace affctx {

template <typename T>
class TensorT {
  static_assert(std::is_floating_point<T>::value, "TensorT holds float or double");

 public:
  TensorT() = default;
  // Zero-filled tensor of the given shape.
  explicit TensorT(const Shape& shape);
  TensorT(const Shape& shape, T fill);

  static TensorT zeros(const Shape& shape) { return TensorT(shape); }
  static TensorT full(const Shape& shape, T value) { return TensorT(shape, value); }
  static TensorT scalar(T value) { return TensorT(Shape{}, value); }
  // Copies `count` values from `src` (count must equal the shape's numel).
  static TensorT from_data(const Shape& shape, const T* src, int64_t count);

  bool defined() const { return static_cast<bool>(storage_); }
  const Shape& shape() const { return shape_; }
  int dim() const { return static_cast<int>(shape_.size()); }
  // Size of dimension `axis` (negative counts from the end).
  int64_t size(int axis) const;
  int64_t numel() const { return numel_; }

  T* data() { return storage_.get(); }
  const T* data() const { return storage_.get(); }
  T& operator[](int64_t i) { return storage_.get()[i]; }
  const T& operator[](int64_t i) const { return storage_.get()[i]; }
  // The single value of a one-element tensor.
  T item() const;

  // Same storage, new shape (numel must match; one -1 entry is inferred).
  TensorT reshape(Shape shape) const;
  // Whether another handle (a reshape view, a saved copy) shares this storage.
  bool storage_shared() const { return storage_.use_count() > 1; }
  // Deep copy.
  TensorT clone() const;
  void fill(T value);
  void zero() { fill(T(0)); }
  // this += other, elementwise; shapes must be equal.
  void add_(const TensorT& other);
  // Converts to another scalar type (used to run the float network in double for gradient checks).
  template <typename U>
  TensorT<U> cast() const {
    TensorT<U> out(shape_);
    for (int64_t i = 0; i < numel_; ++i) out[i] = static_cast<U>((*this)[i]);
    return out;
  }

 private:
  std::shared_ptr<T> storage_;
  Shape shape_;
  int64_t numel_ = 0;
};

// Bytes of tensor storage currently allocated (all scalar types, all threads). Lets tests prove that a training
// step frees what it allocates.
int64_t tensor_live_bytes();

using Tensor = TensorT<float>;
using TensorD = TensorT<double>;

extern template class TensorT<float>;
extern template class TensorT<double>;

}  // namespace affctx
