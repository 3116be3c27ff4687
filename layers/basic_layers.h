// The parameterised building blocks: Conv2d, ConvTranspose2d, Linear. Each owns "weight" and (optionally) "bias"
// and calls the corresponding autograd op. Initialisation follows the public code where it matters (bilinear
// deconvolutions) and He initialisation elsewhere, because training starts from scratch without ImageNet weights.
#pragma once

#include "autograd/ops.h"
#include "layers/module.h"

namespace affctx {

class Conv2d : public Module {
 public:
  // weight: [c_out, c_in/groups, kernel, kernel], He-normal (fan-in); bias: [c_out], zero.
  Conv2d(int c_in, int c_out, int kernel, const Conv2dOptions& opt, Rng& rng, bool bias = true);
  // x: [N, c_in, H, W] -> [N, c_out, OH, OW]
  Variable forward(const Variable& x) const { return conv2d(x, weight, bias, opt); }

  Variable weight, bias;
  Conv2dOptions opt;
};

class ConvTranspose2d : public Module {
 public:
  enum class Init { kBilinear, kHe };
  // weight: [c_in, c_out/groups, kernel, kernel]; kBilinear makes it an upsampler of each channel (FCN/Caffe
  // filler). groups = c_in = c_out is the public code's channel-wise form (one filter per channel).
  ConvTranspose2d(int c_in, int c_out, int kernel, int stride, int pad, Init init, Rng& rng, bool bias = true,
                  int groups = 1);
  Variable forward(const Variable& x) const { return conv_transpose2d(x, weight, bias, opt); }

  Variable weight, bias;
  ConvTranspose2dOptions opt;
};

class Linear : public Module {
 public:
  // weight: [out, in]; init_std > 0 draws N(0, init_std) (the public code's fillers), else He-normal.
  Linear(int in, int out, Rng& rng, double init_std = 0);
  // x: [N, in] -> [N, out]
  Variable forward(const Variable& x) const { return linear(x, weight, bias); }

  Variable weight, bias;
};

}  // namespace affctx
