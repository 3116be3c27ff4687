// Shared by the convolution, pooling and matrix-product tests: seeded random tensors and direct (loop-by-loop)
// reference implementations written straight from the definitions, independent of im2col and GEMM.
#pragma once

#include <cmath>
#include <numeric>

#include "core/random.h"
#include "autograd/tensor.h"

namespace affctx::reference {

template <typename T>
TensorT<T> random_tensor(const Shape& shape, Rng& rng, double lo = -1.0, double hi = 1.0) {
  TensorT<T> t(shape);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = static_cast<T>(rng.uniform(lo, hi));
  return t;
}

template <typename T>
double max_abs_diff(const TensorT<T>& a, const TensorT<T>& b) {
  double worst = 0;
  for (int64_t i = 0; i < a.numel(); ++i) worst = std::max(worst, std::abs(double(a[i]) - double(b[i])));
  return worst;
}

template <typename T>
double dot(const TensorT<T>& a, const TensorT<T>& b) {
  double s = 0;
  for (int64_t i = 0; i < a.numel(); ++i) s += double(a[i]) * double(b[i]);
  return s;
}

struct DirectConv {
  int stride_y = 1, stride_x = 1, pad_y = 0, pad_x = 0, dilation_y = 1, dilation_x = 1, groups = 1;
};

// out[n, co, oy, ox] = bias[co] + sum_{ci in group, ky, kx} x[n, ci, oy*s - p + ky*d, ...] * w[co, ci', ky, kx]
// Also accumulates, for a given grad_out, the gradients of x and w (the same loops read backwards).
inline void direct_conv2d(const TensorD& x, const TensorD& w, const TensorD* bias, const DirectConv& o,
                          TensorD& out, const TensorD* grad_out = nullptr, TensorD* grad_x = nullptr,
                          TensorD* grad_w = nullptr) {
  const int64_t n_ = x.size(0), c_in = x.size(1), h = x.size(2), wd = x.size(3);
  const int64_t c_out = w.size(0), cin_g = w.size(1), kh = w.size(2), kw = w.size(3);
  const int64_t cout_g = c_out / o.groups;
  const int64_t oh = (h + 2 * o.pad_y - o.dilation_y * (kh - 1) - 1) / o.stride_y + 1;
  const int64_t ow = (wd + 2 * o.pad_x - o.dilation_x * (kw - 1) - 1) / o.stride_x + 1;
  out = TensorD({n_, c_out, oh, ow});
  if (grad_x) *grad_x = TensorD(x.shape());
  if (grad_w) *grad_w = TensorD(w.shape());
  for (int64_t n = 0; n < n_; ++n)
    for (int64_t co = 0; co < c_out; ++co) {
      const int64_t grp = co / cout_g;
      for (int64_t oy = 0; oy < oh; ++oy)
        for (int64_t ox = 0; ox < ow; ++ox) {
          const int64_t at = ((n * c_out + co) * oh + oy) * ow + ox;
          double acc = bias ? (*bias)[co] : 0.0;
          const double g = grad_out ? (*grad_out)[at] : 0.0;
          for (int64_t cig = 0; cig < cin_g; ++cig)
            for (int64_t ky = 0; ky < kh; ++ky)
              for (int64_t kx = 0; kx < kw; ++kx) {
                const int64_t iy = oy * o.stride_y - o.pad_y + ky * o.dilation_y;
                const int64_t ix = ox * o.stride_x - o.pad_x + kx * o.dilation_x;
                if (iy < 0 || iy >= h || ix < 0 || ix >= wd) continue;
                const int64_t xi = ((n * c_in + grp * cin_g + cig) * h + iy) * wd + ix;
                const int64_t wi = ((co * cin_g + cig) * kh + ky) * kw + kx;
                acc += x[xi] * w[wi];
                if (grad_x) (*grad_x)[xi] += g * w[wi];
                if (grad_w) (*grad_w)[wi] += g * x[xi];
              }
          out[at] = acc;
        }
    }
}

// The transposed convolution by its scatter definition: every input pixel adds weight-scaled copies of itself
// onto the output. x: [N, C_in, H, W], w: [C_in, C_out/groups, KH, KW].
inline TensorD direct_conv_transpose2d(const TensorD& x, const TensorD& w, const TensorD* bias,
                                       const DirectConv& o, int output_pad_y, int output_pad_x) {
  const int64_t n_ = x.size(0), c_in = x.size(1), h = x.size(2), wd = x.size(3);
  const int64_t cout_g = w.size(1), kh = w.size(2), kw = w.size(3);
  const int64_t c_out = cout_g * o.groups, cin_g = c_in / o.groups;
  const int64_t oh = (h - 1) * o.stride_y - 2 * o.pad_y + o.dilation_y * (kh - 1) + output_pad_y + 1;
  const int64_t ow = (wd - 1) * o.stride_x - 2 * o.pad_x + o.dilation_x * (kw - 1) + output_pad_x + 1;
  TensorD out({n_, c_out, oh, ow});
  for (int64_t n = 0; n < n_; ++n)
    for (int64_t ci = 0; ci < c_in; ++ci) {
      const int64_t grp = ci / cin_g;
      for (int64_t iy = 0; iy < h; ++iy)
        for (int64_t ix = 0; ix < wd; ++ix) {
          const double v = x[((n * c_in + ci) * h + iy) * wd + ix];
          for (int64_t cog = 0; cog < cout_g; ++cog)
            for (int64_t ky = 0; ky < kh; ++ky)
              for (int64_t kx = 0; kx < kw; ++kx) {
                const int64_t oy = iy * o.stride_y - o.pad_y + ky * o.dilation_y;
                const int64_t ox = ix * o.stride_x - o.pad_x + kx * o.dilation_x;
                if (oy < 0 || oy >= oh || ox < 0 || ox >= ow) continue;
                out[((n * c_out + grp * cout_g + cog) * oh + oy) * ow + ox] +=
                    v * w[((ci * cout_g + cog) * kh + ky) * kw + kx];
              }
        }
    }
  if (bias) {
    for (int64_t i = 0; i < out.numel(); ++i) out[i] += (*bias)[(i / (oh * ow)) % c_out];
  }
  return out;
}

}  // namespace affctx::reference
