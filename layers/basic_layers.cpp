#include "layers/basic_layers.h"

#include <stdexcept>
#include <string>

#include "autograd/init.h"

namespace affctx {

Conv2d::Conv2d(int c_in, int c_out, int kernel, const Conv2dOptions& options, Rng& rng, bool with_bias)
    : opt(options) {
  Tensor w({c_out, c_in / options.groups, kernel, kernel});
  init::kaiming_normal(w, rng);
  weight = register_parameter("weight", w);
  if (with_bias) bias = register_parameter("bias", Tensor({c_out}));
}

ConvTranspose2d::ConvTranspose2d(int c_in, int c_out, int kernel, int stride, int pad, Init init_kind, Rng& rng,
                                 bool with_bias, int groups)
    : opt(ConvTranspose2dOptions::square(stride, pad, 0, groups)) {
  if (groups < 1 || c_in % groups != 0 || c_out % groups != 0)
    throw std::invalid_argument("ConvTranspose2d: groups " + std::to_string(groups) + " must divide c_in " +
                                std::to_string(c_in) + " and c_out " + std::to_string(c_out));
  Tensor w({c_in, c_out / groups, kernel, kernel});
  if (init_kind == Init::kBilinear) {
    init::bilinear_upsampling(w);
  } else {
    // fans() reads [c_in, c_out, k, k] as a conv weight, so its "fan_out" (c_in*k*k) is the side that feeds one
    // output pixel here (c_in*k*k/stride^2 taps in fact: this errs towards smaller weights).
    init::kaiming_normal(w, rng, init::FanMode::kFanOut);
  }
  weight = register_parameter("weight", w);
  if (with_bias) bias = register_parameter("bias", Tensor({c_out}));
}

Linear::Linear(int in, int out, Rng& rng, double init_std) {
  Tensor w({out, in});
  if (init_std > 0) {
    init::normal(w, rng, 0.0, init_std);
  } else {
    init::kaiming_normal(w, rng);
  }
  weight = register_parameter("weight", w);
  bias = register_parameter("bias", Tensor({out}));
}

}  // namespace affctx
