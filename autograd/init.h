// Parameter initialisers. Each fills a tensor in place from the caller's Rng. Fans follow PyTorch's convention
// for a weight [out, in, kh, kw]: fan_in = in*kh*kw, fan_out = out*kh*kw.
#pragma once

#include "core/random.h"
#include "autograd/tensor.h"

namespace affctx::init {

enum class FanMode { kFanIn, kFanOut };

template <typename T> void constant(TensorT<T>& w, double value);
template <typename T> void normal(TensorT<T>& w, Rng& rng, double mean, double stddev);
template <typename T> void uniform(TensorT<T>& w, Rng& rng, double lo, double hi);
// He et al. 2015, for ReLU networks: std = sqrt(2 / fan).
template <typename T> void kaiming_normal(TensorT<T>& w, Rng& rng, FanMode mode = FanMode::kFanIn);
// Bound sqrt(6 / fan).
template <typename T> void kaiming_uniform(TensorT<T>& w, Rng& rng, FanMode mode = FanMode::kFanIn);
// Glorot & Bengio 2010: uniform with bound sqrt(6 / (fan_in + fan_out)).
template <typename T> void xavier_uniform(TensorT<T>& w, Rng& rng);
// Bilinear-upsampling kernel for a deconvolution weight [C_in, C_out/groups, K, K] (FCN/Caffe "bilinear"
// filler): channel c of the input feeds channel c of the output (when C_in == C_out/groups or groups == C_in),
// other pairs are 0.
template <typename T> void bilinear_upsampling(TensorT<T>& w);

// (fan_in, fan_out) of a weight tensor of rank >= 2.
std::pair<int64_t, int64_t> fans(const Shape& shape);

}  // namespace affctx::init
