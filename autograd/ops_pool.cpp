// max_pool2d: forward and backward side by side; the forward keeps the argmax of each window for the backward.
#include <memory>
#include <vector>

#include "autograd/kernels/pool.h"
#include "autograd/ops.h"

namespace affctx {

template <typename T>
Var<T> max_pool2d(const Var<T>& x, const Pool2dOptions& opt) {
  const char* op = "max_pool2d";
  check_shape(x.dim() == 4, op, "input " + shape_str(x.shape()) + ": need [N, C, H, W]");
  const std::string options = "kernel " + std::to_string(opt.kernel_y) + "x" + std::to_string(opt.kernel_x) +
                              ", stride " + std::to_string(opt.stride_y) + "x" + std::to_string(opt.stride_x) +
                              ", pad " + std::to_string(opt.pad_y) + "x" + std::to_string(opt.pad_x);
  // As in PyTorch: padding beyond half the kernel would give windows made only of padding.
  check_shape(opt.kernel_y > 0 && opt.kernel_x > 0 && opt.stride_y > 0 && opt.stride_x > 0 && opt.pad_y >= 0 &&
                  opt.pad_x >= 0 && 2 * opt.pad_y <= opt.kernel_y && 2 * opt.pad_x <= opt.kernel_x,
              op, options + ": need kernel, stride > 0 and 0 <= pad <= kernel / 2");
  kernels::PoolGeometry g;
  g.planes = x.size(0) * x.size(1), g.height = x.size(2), g.width = x.size(3);
  g.kernel_y = opt.kernel_y, g.kernel_x = opt.kernel_x, g.stride_y = opt.stride_y, g.stride_x = opt.stride_x;
  g.pad_y = opt.pad_y, g.pad_x = opt.pad_x;
  g.out_h = kernels::PoolGeometry::output_size(g.height, g.kernel_y, g.stride_y, g.pad_y, opt.ceil_mode);
  g.out_w = kernels::PoolGeometry::output_size(g.width, g.kernel_x, g.stride_x, g.pad_x, opt.ceil_mode);
  check_shape(g.out_h > 0 && g.out_w > 0, op, "input " + shape_str(x.shape()) + " is smaller than " + options);

  // x: [N, C, H, W] -> out: [N, C, OH, OW], argmax: one plane index per output
  TensorT<T> out({x.size(0), x.size(1), g.out_h, g.out_w});
  auto argmax = std::make_shared<std::vector<int64_t>>(out.numel());
  kernels::max_pool2d_forward<T>(g, x.value().data(), out.data(), argmax->data());
  const Shape in_shape = x.shape();
  return make_result<T>(out, {x}, [g, argmax, in_shape](const TensorT<T>& grad, GradSink<T>& sink) {
    TensorT<T> gx(in_shape);
    kernels::max_pool2d_backward<T>(g, grad.data(), argmax->data(), gx.data());
    sink.add(0, gx);
  }, op);
}

template Var<float> max_pool2d<float>(const Var<float>&, const Pool2dOptions&);
template Var<double> max_pool2d<double>(const Var<double>&, const Pool2dOptions&);

}  // namespace affctx
