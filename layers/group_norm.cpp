#include "layers/group_norm.h"

namespace affctx {

template <typename T>
Var<T> group_norm(const Var<T>& x, int groups, const Var<T>& gamma, const Var<T>& beta, double eps) {
  check_shape(x.dim() == 4, "group_norm", "input must be [N, C, H, W], got " + shape_str(x.shape()));
  const int64_t n = x.size(0), c = x.size(1);
  check_shape(groups >= 1 && c % groups == 0, "group_norm",
              "channels " + std::to_string(c) + " not divisible into " + std::to_string(groups) + " groups");
  check_shape(gamma.shape() == Shape{c} && beta.shape() == Shape{c}, "group_norm",
              "gamma " + shape_str(gamma.shape()) + " and beta " + shape_str(beta.shape()) + " must be [C]");
  // x: [N, C, H, W] -> [N, G, C/G * H * W]; statistics over the last axis.
  const Var<T> grouped = reshape(x, {n, groups, -1});
  const Var<T> centered = sub(grouped, mean(grouped, {2}, true));
  const Var<T> variance = mean(mul(centered, centered), {2}, true);
  const Var<T> normed = reshape(div(centered, sqrt(add_scalar(variance, eps))), x.shape());
  return add(mul(normed, reshape(gamma, {1, c, 1, 1})), reshape(beta, {1, c, 1, 1}));
}

GroupNorm::GroupNorm(int channels, int groups) : groups_(std::max(1, std::min(groups, channels))) {
  while (channels % groups_ != 0) --groups_;
  gamma_ = register_parameter("weight", Tensor({channels}, 1.0f));
  beta_ = register_parameter("bias", Tensor({channels}));
}

template Var<float> group_norm<float>(const Var<float>&, int, const Var<float>&, const Var<float>&, double);
template Var<double> group_norm<double>(const Var<double>&, int, const Var<double>&, const Var<double>&, double);

}  // namespace affctx
