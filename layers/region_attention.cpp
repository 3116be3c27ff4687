#include "layers/region_attention.h"

#include <stdexcept>

namespace affctx {

template <typename T>
Var<T> region_attention(const Var<T>& a, const Var<T>& q_w, const Var<T>& q_b, const Var<T>& k_w,
                        const Var<T>& k_b, const Var<T>& v_w, const Var<T>& v_b, const Var<T>& alpha,
                        bool code_softmax_axis) {
  check_shape(a.dim() == 4, "region_attention", "input must be [R, C, u, v], got " + shape_str(a.shape()));
  const int64_t r = a.size(0), c = a.size(1), n = a.size(2) * a.size(3);
  const Conv2dOptions one_by_one;
  // q, k: [R, C/8, n]; v: [R, C, n]
  Var<T> q = reshape(conv2d(a, q_w, q_b, one_by_one), {r, q_w.size(0), n});
  Var<T> k = reshape(conv2d(a, k_w, k_b, one_by_one), {r, k_w.size(0), n});
  Var<T> v = reshape(conv2d(a, v_w, v_b, one_by_one), {r, c, n});
  // energy[i][j] = Q_i . K_j : [R, n(i), n(j)]; softmax over i (axis 1) gives w[i][j] = w_ji (the paper); the
  // public code's softmax over j (axis 2) normalises each i's weights over the outputs instead.
  Var<T> energy = bmm(transpose(q, 1, 2), k);
  Var<T> w = softmax(energy, code_softmax_axis ? 2 : 1);
  // out[:, j] = sum_i w_ji V_i : [R, C, n(i)] x [R, n(i), n(j)] -> [R, C, n(j)]
  Var<T> attended = reshape(bmm(v, w), a.shape());
  return add(mul(attended, alpha), a);
}

RegionAttention::RegionAttention(int channels, const std::string& alpha_mode, Rng& rng,
                                 const std::string& softmax_axis) {
  if (softmax_axis != "paper" && softmax_axis != "code")
    throw std::invalid_argument("model.attention_softmax: expected 'paper' or 'code', got '" + softmax_axis + "'");
  code_softmax_axis_ = softmax_axis == "code";
  const int reduced = std::max(1, channels / 8);
  query_ = std::make_unique<Conv2d>(channels, reduced, 1, Conv2dOptions(), rng);
  key_ = std::make_unique<Conv2d>(channels, reduced, 1, Conv2dOptions(), rng);
  value_ = std::make_unique<Conv2d>(channels, channels, 1, Conv2dOptions(), rng);
  register_module("query", *query_);
  register_module("key", *key_);
  register_module("value", *value_);
  if (alpha_mode == "scalar") {
    alpha_ = register_parameter("alpha", Tensor({1}, 0.0f));
  } else if (alpha_mode == "per_channel") {
    alpha_ = register_parameter("alpha", Tensor({1, channels, 1, 1}, 1.0f));
  } else {
    throw std::invalid_argument("model.attention_alpha: expected 'scalar' or 'per_channel', got '" + alpha_mode + "'");
  }
}

Variable RegionAttention::forward(const Variable& a) const {
  return region_attention<float>(a, query_->weight, query_->bias, key_->weight, key_->bias, value_->weight,
                                 value_->bias, alpha_, code_softmax_axis_);
}

template Var<float> region_attention<float>(const Var<float>&, const Var<float>&, const Var<float>&,
                                            const Var<float>&, const Var<float>&, const Var<float>&,
                                            const Var<float>&, const Var<float>&, bool);
template Var<double> region_attention<double>(const Var<double>&, const Var<double>&, const Var<double>&,
                                              const Var<double>&, const Var<double>&, const Var<double>&,
                                              const Var<double>&, const Var<double>&, bool);

}  // namespace affctx
