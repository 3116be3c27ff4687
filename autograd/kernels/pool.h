// Max pooling over plain NCHW pointers. The forward records, for each output, which input pixel won, so the
// backward is a plain scatter that needs neither the input nor a second search.
#pragma once

#include <cstdint>

namespace affctx::kernels {

// planes = batch * channels images of [height, width] -> [out_h, out_w] each. Windows start at
// o * stride - pad and are clipped to the image (padding never wins); the caller guarantees every window holds
// at least one pixel (pad < kernel, and ceil mode drops a last window that would start in the padding).
struct PoolGeometry {
  int64_t planes = 0, height = 0, width = 0;
  int kernel_y = 2, kernel_x = 2;
  int stride_y = 2, stride_x = 2;
  int pad_y = 0, pad_x = 0;
  int64_t out_h = 0, out_w = 0;

  // PyTorch's rule: floor or ceil of (size + 2 pad - kernel) / stride, plus 1; in ceil mode a last window that
  // would start past the image and its left padding is dropped.
  static int64_t output_size(int64_t size, int kernel, int stride, int pad, bool ceil_mode);
};

// out[i] = max of window i; argmax[i] = the index within its plane (y * width + x) of the first maximum in
// row-major order (NaN counts as the maximum, as in PyTorch). Both are overwritten.
template <typename T>
void max_pool2d_forward(const PoolGeometry& g, const T* x, T* out, int64_t* argmax);

// grad_x += scatter of grad_out to the recorded argmax (grad_x: [planes, height, width]).
template <typename T>
void max_pool2d_backward(const PoolGeometry& g, const T* grad_out, const int64_t* argmax, T* grad_x);

}  // namespace affctx::kernels
