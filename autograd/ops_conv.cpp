// conv2d and conv_transpose2d: forward and backward side by side. A transposed convolution is the adjoint of a
// convolution, so both run on the same three kernels (kernels/conv2d.h) with input and output swapped.
#include "autograd/flops.h"
#include "autograd/kernels/conv2d.h"
#include "autograd/ops.h"

namespace affctx {
namespace {

using kernels::ConvGeometry;

std::string describe(const char* what, const Shape& s) { return std::string(what) + " " + shape_str(s); }

template <typename T>
void add_channel_bias(const T* bias, int64_t batch, int64_t channels, int64_t pixels, T* out) {
#pragma omp parallel for schedule(static) if (batch * channels * pixels > (int64_t(1) << 15))
  for (int64_t nc = 0; nc < batch * channels; ++nc) {
    const T b = bias[nc % channels];
    T* row = out + nc * pixels;
    for (int64_t p = 0; p < pixels; ++p) row[p] += b;
  }
}

void check_options(const char* op, int stride_y, int stride_x, int pad_y, int pad_x, int dilation_y,
                   int dilation_x, int groups) {
  check_shape(stride_y > 0 && stride_x > 0 && pad_y >= 0 && pad_x >= 0 && dilation_y > 0 && dilation_x > 0 &&
                  groups > 0,
              op,
              "need stride > 0, pad >= 0, dilation > 0, groups > 0; got stride " + std::to_string(stride_y) + "x" +
                  std::to_string(stride_x) + ", pad " + std::to_string(pad_y) + "x" + std::to_string(pad_x) +
                  ", dilation " + std::to_string(dilation_y) + "x" + std::to_string(dilation_x) + ", groups " +
                  std::to_string(groups));
}

}  // namespace

template <typename T>
Var<T> conv2d(const Var<T>& x, const Var<T>& weight, const Var<T>& bias, const Conv2dOptions& opt) {
  const char* op = "conv2d";
  check_options(op, opt.stride_y, opt.stride_x, opt.pad_y, opt.pad_x, opt.dilation_y, opt.dilation_x, opt.groups);
  const std::string shapes = describe("input", x.shape()) + " and " + describe("weight", weight.shape());
  check_shape(x.dim() == 4 && weight.dim() == 4, op, shapes + ": need [N, C_in, H, W] and [C_out, C_in/groups, KH, KW]");
  ConvGeometry g;
  g.batch = x.size(0), g.c_in = x.size(1), g.height = x.size(2), g.width = x.size(3);
  g.c_out = weight.size(0), g.kernel_h = weight.size(2), g.kernel_w = weight.size(3);
  g.stride_y = opt.stride_y, g.stride_x = opt.stride_x, g.pad_y = opt.pad_y, g.pad_x = opt.pad_x;
  g.dilation_y = opt.dilation_y, g.dilation_x = opt.dilation_x, g.groups = opt.groups;
  check_shape(g.c_in % g.groups == 0 && g.c_out % g.groups == 0 && weight.size(1) * g.groups == g.c_in, op,
              shapes + ": channel mismatch for groups " + std::to_string(g.groups));
  check_shape(!bias.defined() || (bias.dim() == 1 && bias.size(0) == g.c_out), op,
              describe("bias", bias.defined() ? bias.shape() : Shape{}) + " for " + shapes + ": need [C_out]");
  g.out_h = ConvGeometry::output_size(g.height, g.kernel_h, g.stride_y, g.pad_y, g.dilation_y);
  g.out_w = ConvGeometry::output_size(g.width, g.kernel_w, g.stride_x, g.pad_x, g.dilation_x);
  check_shape(g.out_h > 0 && g.out_w > 0, op, shapes + ": the (dilated) kernel is larger than the padded input");

  // x: [N, C_in, H, W] -> out: [N, C_out, OH, OW]
  TensorT<T> out({g.batch, g.c_out, g.out_h, g.out_w});
  kernels::conv2d_forward<T>(g, x.value().data(), weight.value().data(),
                             bias.defined() ? bias.value().data() : nullptr, out.data());
  count_flops(2.0 * g.batch * g.c_out * g.out_h * g.out_w * (g.c_in / g.groups) * g.kernel_h * g.kernel_w);

  // grad_x needs the weight, grad_weight needs the input: keep only what will be used.
  TensorT<T> saved_x = weight.requires_grad() ? x.value() : TensorT<T>();
  TensorT<T> saved_w = x.requires_grad() ? weight.value() : TensorT<T>();
  return make_result<T>(out, {x, weight, bias}, [g, saved_x, saved_w](const TensorT<T>& grad, GradSink<T>& sink) {
    TensorT<T> gx, gw;
    if (sink.needs(0)) gx = TensorT<T>({g.batch, g.c_in, g.height, g.width});
    if (sink.needs(1)) gw = TensorT<T>({g.c_out, g.c_in / g.groups, g.kernel_h, g.kernel_w});
    kernels::conv2d_backward<T>(g, saved_x.data(), saved_w.data(), grad.data(), gx.data(), gw.data());
    if (gx.defined()) sink.add(0, gx);
    if (gw.defined()) sink.add(1, gw);
    if (sink.needs(2)) {
      TensorT<T> gb({g.c_out});
      kernels::conv2d_bias_grad<T>(g.batch, g.c_out, g.out_h * g.out_w, grad.data(), gb.data());
      sink.add(2, gb);
    }
  }, op);
}

template <typename T>
Var<T> conv_transpose2d(const Var<T>& x, const Var<T>& weight, const Var<T>& bias,
                        const ConvTranspose2dOptions& opt) {
  const char* op = "conv_transpose2d";
  check_options(op, opt.stride_y, opt.stride_x, opt.pad_y, opt.pad_x, opt.dilation_y, opt.dilation_x, opt.groups);
  const std::string shapes = describe("input", x.shape()) + " and " + describe("weight", weight.shape());
  check_shape(x.dim() == 4 && weight.dim() == 4, op, shapes + ": need [N, C_in, H, W] and [C_in, C_out/groups, KH, KW]");
  const int64_t batch = x.size(0), c_in = x.size(1), height = x.size(2), width = x.size(3);
  const int64_t c_out = weight.size(1) * opt.groups, kernel_h = weight.size(2), kernel_w = weight.size(3);
  check_shape(weight.size(0) == c_in && c_in % opt.groups == 0, op,
              shapes + ": channel mismatch for groups " + std::to_string(opt.groups));
  check_shape(!bias.defined() || (bias.dim() == 1 && bias.size(0) == c_out), op,
              describe("bias", bias.defined() ? bias.shape() : Shape{}) + " for " + shapes + ": need [C_out]");
  // PyTorch's rule: the output padding picks one of the sizes that stride (or dilation) makes ambiguous.
  check_shape(opt.output_pad_y >= 0 && opt.output_pad_x >= 0 &&
                  opt.output_pad_y < std::max(opt.stride_y, opt.dilation_y) &&
                  opt.output_pad_x < std::max(opt.stride_x, opt.dilation_x),
              op, "output padding " + std::to_string(opt.output_pad_y) + "x" + std::to_string(opt.output_pad_x) +
                      " must be >= 0 and smaller than the stride or the dilation");
  const int64_t out_h = (height - 1) * opt.stride_y - 2 * opt.pad_y + opt.dilation_y * (kernel_h - 1) +
                        opt.output_pad_y + 1;
  const int64_t out_w = (width - 1) * opt.stride_x - 2 * opt.pad_x + opt.dilation_x * (kernel_w - 1) +
                        opt.output_pad_x + 1;
  check_shape(out_h > 0 && out_w > 0, op, shapes + ": the padding leaves an empty output");

  // The convolution this op is the adjoint of: from the output [N, C_out, OH, OW] to x [N, C_in, H, W], with
  // weight [C_in, C_out/groups, KH, KW] in conv2d's layout ([conv c_out, conv c_in/groups, KH, KW]).
  ConvGeometry g;
  g.batch = batch, g.c_in = c_out, g.height = out_h, g.width = out_w;
  g.c_out = c_in, g.kernel_h = kernel_h, g.kernel_w = kernel_w;
  g.stride_y = opt.stride_y, g.stride_x = opt.stride_x, g.pad_y = opt.pad_y, g.pad_x = opt.pad_x;
  g.dilation_y = opt.dilation_y, g.dilation_x = opt.dilation_x, g.groups = opt.groups;
  g.out_h = height, g.out_w = width;

  // x: [N, C_in, H, W] -> out: [N, C_out, OH, OW] = conv2d's input gradient for "grad_out" x
  TensorT<T> out({batch, c_out, out_h, out_w});
  kernels::conv2d_backward<T>(g, nullptr, weight.value().data(), x.value().data(), out.data(), nullptr);
  if (bias.defined()) add_channel_bias(bias.value().data(), batch, c_out, out_h * out_w, out.data());
  count_flops(2.0 * batch * c_in * height * width * (c_out / opt.groups) * kernel_h * kernel_w);  // per input pixel

  TensorT<T> saved_x = weight.requires_grad() ? x.value() : TensorT<T>();
  TensorT<T> saved_w = x.requires_grad() ? weight.value() : TensorT<T>();
  return make_result<T>(out, {x, weight, bias}, [g, saved_x, saved_w](const TensorT<T>& grad, GradSink<T>& sink) {
    if (sink.needs(0)) {  // grad_x = conv2d(grad, weight): [N, C_out, OH, OW] -> [N, C_in, H, W]
      TensorT<T> gx({g.batch, g.c_out, g.out_h, g.out_w});
      kernels::conv2d_forward<T>(g, grad.data(), saved_w.data(), nullptr, gx.data());
      sink.add(0, gx);
    }
    if (sink.needs(1)) {  // conv2d's weight gradient with input grad and output gradient x
      TensorT<T> gw({g.c_out, g.c_in / g.groups, g.kernel_h, g.kernel_w});
      kernels::conv2d_backward<T>(g, grad.data(), nullptr, saved_x.data(), nullptr, gw.data());
      sink.add(1, gw);
    }
    if (sink.needs(2)) {
      TensorT<T> gb({g.c_in});
      kernels::conv2d_bias_grad<T>(g.batch, g.c_in, g.height * g.width, grad.data(), gb.data());
      sink.add(2, gb);
    }
  }, op);
}

#define AFFCTX_INSTANTIATE(T)                                                                              \
  template Var<T> conv2d<T>(const Var<T>&, const Var<T>&, const Var<T>&, const Conv2dOptions&);          \
  template Var<T> conv_transpose2d<T>(const Var<T>&, const Var<T>&, const Var<T>&,                       \
                                      const ConvTranspose2dOptions&);
AFFCTX_INSTANTIATE(float)
AFFCTX_INSTANTIATE(double)
#undef AFFCTX_INSTANTIATE

}  // namespace affctx
