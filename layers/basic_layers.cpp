#include "layers/basic_layers.h"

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
                                 bool with_bias)
    : opt(ConvTranspose2dOptions::square(stride, pad)) {
  Tensor w({c_in, c_out, kernel, kernel});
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
