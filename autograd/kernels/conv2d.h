// 2-D convolution kernels (cross-correlation, as in every deep-learning framework) over plain NCHW pointers:
// tiled im2col + GEMM with a bounded per-thread scratch buffer; no im2col at all for 1x1 stride-1 unpadded
// kernels; a direct register-blocked kernel for stride-1 convolutions with few input channels
// (conv2d_direct.h). With stride 1 the input gradient is itself a convolution (flipped kernel, "full" padding)
// and runs through the forward kernels. A transposed convolution is the adjoint of a convolution, so
// conv_transpose2d runs on these same kernels with the roles of input and output swapped.
//
// Threading: each kernel runs one OpenMP loop, with single-threaded GEMMs inside it (see gemm.h). Scatter-adds
// (col2im) are split over input channels, so no two threads ever add into the same pixel.
#pragma once

#include <cstdint>

namespace affctx::kernels {

// x: [batch, c_in, height, width], weight: [c_out, c_in/groups, kernel_h, kernel_w],
// out: [batch, c_out, out_h, out_w]. The caller checks the sizes (c_in and c_out divisible by groups, out_h and
// out_w consistent with the padding, stride and dilation).
struct ConvGeometry {
  int64_t batch = 0, c_in = 0, height = 0, width = 0;
  int64_t c_out = 0, kernel_h = 1, kernel_w = 1;
  int stride_y = 1, stride_x = 1;
  int pad_y = 0, pad_x = 0;
  int dilation_y = 1, dilation_x = 1;
  int groups = 1;
  int64_t out_h = 0, out_w = 0;

  // The output size along one axis: floor((size + 2 pad - dilation (kernel - 1) - 1) / stride) + 1.
  static int64_t output_size(int64_t size, int64_t kernel, int stride, int pad, int dilation);
  // 1x1, stride 1, no padding: the convolution is a plain matrix product over the pixels.
  bool pointwise() const;
};

// out = conv(x, weight) + bias (bias: [c_out] or nullptr). out is overwritten.
template <typename T>
void conv2d_forward(const ConvGeometry& g, const T* x, const T* weight, const T* bias, T* out);

// Gradients of conv2d_forward from grad_out: [batch, c_out, out_h, out_w]. grad_x (shape of x) and
// grad_weight (shape of weight) are overwritten; either may be nullptr when not needed. x is read only for
// grad_weight, weight only for grad_x. The bias gradient is a plain sum over grad_out (see conv2d_bias_grad).
template <typename T>
void conv2d_backward(const ConvGeometry& g, const T* x, const T* weight, const T* grad_out, T* grad_x,
                     T* grad_weight);

// grad_bias[c] = sum over batch and pixels of grad_out[:, c] (grad_out: [batch, channels, pixels]); overwritten.
template <typename T>
void conv2d_bias_grad(int64_t batch, int64_t channels, int64_t pixels, const T* grad_out, T* grad_bias);

}  // namespace affctx::kernels
