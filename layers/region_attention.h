// Region self-attention (AffContext, after SAGAN): every pixel of a region attends to every pixel of the same
// region. For RoI features A: [R, C, u, v],
//   Q = Wq A, K = Wk A (1x1 convs to C/8 channels), V = Wv A (1x1 conv to C),
//   w_ji = softmax over the u*v positions i of Q_i^T K_j,   B_j = alpha * sum_i w_ji V_i + A_j.
// alpha is either one learnt scalar initialised to 0 (the paper) or a per-channel scale initialised to 1 (the
// public code). The public code also normalises the other axis: its weights sum to 1 over the outputs j for each
// position i (softmax_j of Q_i^T K_j), while B_j still sums over i, so B_j is no longer a weighted mean of V;
// `code_softmax_axis` (model.attention_softmax: code) reproduces that, the default is the paper's form. Built from
// primitive ops, so its gradient is theirs; the free function is templated so it can be gradient-checked in double.
#pragma once

#include <memory>
#include <string>

#include "layers/basic_layers.h"

namespace affctx {

// a: [R, C, u, v]; q_w, k_w: [C/8, C, 1, 1]; v_w: [C, C, 1, 1]; biases [C/8], [C/8], [C];
// alpha: [1] (scalar) or [1, C, 1, 1] (per channel) -> [R, C, u, v]
template <typename T>
Var<T> region_attention(const Var<T>& a, const Var<T>& q_w, const Var<T>& q_b, const Var<T>& k_w,
                        const Var<T>& k_b, const Var<T>& v_w, const Var<T>& v_b, const Var<T>& alpha,
                        bool code_softmax_axis = false);

class RegionAttention : public Module {
 public:
  // alpha_mode: "scalar" or "per_channel"; softmax_axis: "paper" or "code".
  RegionAttention(int channels, const std::string& alpha_mode, Rng& rng, const std::string& softmax_axis = "paper");
  Variable forward(const Variable& a) const;

 private:
  std::unique_ptr<Conv2d> query_, key_, value_;
  bool code_softmax_axis_ = false;
  Variable alpha_;
};

}  // namespace affctx
