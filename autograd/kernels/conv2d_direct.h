// Direct stride-1 convolution for few input channels, where im2col + GEMM spends more time copying patches than
// multiplying (16 channels x 9 taps: each unfolded value is used by only 16 multiply-adds). Each step keeps a
// block of output channels x one vector of output pixels in registers and streams the zero-padded input.
#pragma once

#include "autograd/kernels/conv2d.h"

namespace affctx::kernels {

// Whether conv2d_direct_forward handles this geometry: stride 1, at most 1200 unfolded rows
// (c_in/groups * KH * KW) per group, where it beats im2col + GEMM, and at least 4 output channels per
// group (fewer would leave most of a register block idle); not for 1x1 stride-1 unpadded kernels (a plain GEMM).
bool conv2d_direct_applies(const ConvGeometry& g);

// Same contract as conv2d_forward (out overwritten, bias nullable), for geometries conv2d_direct_applies to.
template <typename T>
void conv2d_direct_forward(const ConvGeometry& g, const T* x, const T* weight, const T* bias, T* out);

}  // namespace affctx::kernels
