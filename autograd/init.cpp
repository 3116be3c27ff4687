#include "autograd/init.h"

#include <cmath>

namespace affctx::init {

std::pair<int64_t, int64_t> fans(const Shape& shape) {
  check_shape(shape.size() >= 2, "init::fans", "weight of shape " + shape_str(shape) + " has rank < 2");
  int64_t receptive = 1;
  for (size_t i = 2; i < shape.size(); ++i) receptive *= shape[i];
  return {shape[1] * receptive, shape[0] * receptive};
}

template <typename T>
void constant(TensorT<T>& w, double value) {
  w.fill(static_cast<T>(value));
}

template <typename T>
void normal(TensorT<T>& w, Rng& rng, double mean, double stddev) {
  for (int64_t i = 0; i < w.numel(); ++i) w[i] = static_cast<T>(rng.normal(mean, stddev));
}

template <typename T>
void uniform(TensorT<T>& w, Rng& rng, double lo, double hi) {
  for (int64_t i = 0; i < w.numel(); ++i) w[i] = static_cast<T>(rng.uniform(lo, hi));
}

template <typename T>
void kaiming_normal(TensorT<T>& w, Rng& rng, FanMode mode) {
  const auto [fan_in, fan_out] = fans(w.shape());
  const double fan = static_cast<double>(mode == FanMode::kFanIn ? fan_in : fan_out);
  normal(w, rng, 0.0, std::sqrt(2.0 / fan));
}

template <typename T>
void kaiming_uniform(TensorT<T>& w, Rng& rng, FanMode mode) {
  const auto [fan_in, fan_out] = fans(w.shape());
  const double fan = static_cast<double>(mode == FanMode::kFanIn ? fan_in : fan_out);
  const double bound = std::sqrt(6.0 / fan);
  uniform(w, rng, -bound, bound);
}

template <typename T>
void xavier_uniform(TensorT<T>& w, Rng& rng) {
  const auto [fan_in, fan_out] = fans(w.shape());
  const double bound = std::sqrt(6.0 / static_cast<double>(fan_in + fan_out));
  uniform(w, rng, -bound, bound);
}

template <typename T>
void bilinear_upsampling(TensorT<T>& w) {
  check_shape(w.dim() == 4 && w.size(2) == w.size(3), "init::bilinear_upsampling",
              "needs a square deconvolution weight [C_in, C_out/groups, K, K], got " + shape_str(w.shape()));
  const int64_t c_in = w.size(0), c_out_g = w.size(1), k = w.size(2);
  // Caffe's BilinearFiller: f = ceil(k/2), c = (2f - 1 - f%2) / (2f), weight = (1-|x/f-c|)(1-|y/f-c|).
  const double f = std::ceil(k / 2.0);
  const double c = (2 * f - 1 - std::fmod(f, 2.0)) / (2 * f);
  w.zero();
  for (int64_t i = 0; i < c_in; ++i) {
    // With groups, input channel i feeds output channel i % c_out_g of its group; the diagonal pairing makes
    // each channel upsample itself (the only use of this filler).
    const int64_t o = c_out_g == 1 ? 0 : i % c_out_g;
    for (int64_t y = 0; y < k; ++y)
      for (int64_t x = 0; x < k; ++x)
        w[((i * c_out_g + o) * k + y) * k + x] =
            static_cast<T>((1 - std::abs(x / f - c)) * (1 - std::abs(y / f - c)));
  }
}

#define AFFCTX_INSTANTIATE_INIT(T)                                          \
  template void constant<T>(TensorT<T>&, double);                           \
  template void normal<T>(TensorT<T>&, Rng&, double, double);               \
  template void uniform<T>(TensorT<T>&, Rng&, double, double);              \
  template void kaiming_normal<T>(TensorT<T>&, Rng&, FanMode);              \
  template void kaiming_uniform<T>(TensorT<T>&, Rng&, FanMode);             \
  template void xavier_uniform<T>(TensorT<T>&, Rng&);                       \
  template void bilinear_upsampling<T>(TensorT<T>&);
AFFCTX_INSTANTIATE_INIT(float)
AFFCTX_INSTANTIATE_INIT(double)

}  // namespace affctx::init
