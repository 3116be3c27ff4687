// conv2d and conv_transpose2d: values against direct loops, gradients against finite differences (double), and
// the contracts of the backward (accumulates, computes only what is needed).
#include <gtest/gtest.h>

#include "autograd/gradcheck.h"
#include "autograd/kernels/conv2d_direct.h"
#include "autograd/ops.h"
#include "tests/autograd/conv_test_util.h"

namespace affctx {
namespace {

using reference::DirectConv;
using reference::random_tensor;

struct ConvCase {
  const char* name;
  Shape x, w;
  Conv2dOptions opt;
  bool bias;
};

DirectConv direct(const Conv2dOptions& o) {
  return {o.stride_y, o.stride_x, o.pad_y, o.pad_x, o.dilation_y, o.dilation_x, o.groups};
}

// Odd, non-square shapes; each case exercises one feature of the geometry.
const std::vector<ConvCase>& conv_cases() {
  static const std::vector<ConvCase> cases = {
      {"stride2_pad1_bias", {2, 3, 7, 6}, {4, 3, 3, 3}, Conv2dOptions::square(2, 1), true},
      {"dilation2_pad2_groups2", {2, 4, 7, 9}, {6, 2, 3, 3}, Conv2dOptions::square(1, 2, 2, 2), false},
      {"depthwise_stride21", {2, 3, 6, 5}, {3, 1, 3, 3}, {2, 1, 1, 0, 1, 1, 3}, true},
      {"pointwise_1x1", {2, 5, 4, 7}, {3, 5, 1, 1}, Conv2dOptions::square(1, 0), true},
      {"pointwise_1x1_groups", {2, 4, 3, 5}, {6, 2, 1, 1}, Conv2dOptions::square(1, 0, 1, 2), false},
      {"1x1_stride2_pad1", {2, 3, 5, 6}, {2, 3, 1, 1}, Conv2dOptions::square(2, 1), true},
      {"kernel2x3_stride12", {2, 2, 5, 9}, {3, 2, 2, 3}, {1, 2, 0, 1, 1, 2, 1}, false},
      // stride 1 with >= 4 output channels per group: the direct kernel, rows wider than one vector of pixels
      {"direct_wide_dilated", {2, 3, 5, 19}, {5, 3, 3, 3}, {1, 1, 1, 2, 1, 2, 1}, true},
      {"direct_groups2_kernel3x2", {2, 4, 4, 18}, {8, 2, 3, 2}, {1, 1, 1, 0, 1, 1, 2}, false},
  };
  return cases;
}

TEST(Conv2d, ForwardAndBackwardMatchDirectLoops) {
  Rng rng(7);
  for (const auto& c : conv_cases()) {
    SCOPED_TRACE(c.name);
    const TensorD x = random_tensor<double>(c.x, rng), w = random_tensor<double>(c.w, rng);
    const TensorD b = random_tensor<double>({c.w[0]}, rng);
    TensorD expected, expected_gx, expected_gw;
    VariableD vx(x, true), vw(w, true), vb(b, true);
    VariableD y = conv2d(vx, vw, c.bias ? vb : VariableD(), c.opt);
    const TensorD g = random_tensor<double>(y.shape(), rng);
    reference::direct_conv2d(x, w, c.bias ? &b : nullptr, direct(c.opt), expected, &g, &expected_gx, &expected_gw);
    ASSERT_EQ(y.shape(), expected.shape());
    EXPECT_LT(reference::max_abs_diff(y.value(), expected), 1e-12);
    y.backward(g);
    EXPECT_LT(reference::max_abs_diff(vx.grad(), expected_gx), 1e-12);
    EXPECT_LT(reference::max_abs_diff(vw.grad(), expected_gw), 1e-12);
    if (c.bias) {
      ASSERT_TRUE(vb.grad().defined());
      for (int64_t co = 0; co < c.w[0]; ++co) {
        double s = 0;
        for (int64_t i = 0; i < g.numel(); ++i) if ((i / (y.size(2) * y.size(3))) % c.w[0] == co) s += g[i];
        EXPECT_NEAR(vb.grad()[co], s, 1e-12);
      }
    } else {
      EXPECT_FALSE(vb.grad().defined());
    }
  }
}

// The cases above reach both forward kernels: the direct one and im2col + GEMM.
TEST(Conv2d, CasesCoverTheDirectAndTheGemmKernels) {
  int direct = 0, gemm = 0;
  for (const auto& c : conv_cases()) {
    kernels::ConvGeometry g;
    g.c_in = c.x[1], g.c_out = c.w[0], g.kernel_h = c.w[2], g.kernel_w = c.w[3];
    g.stride_y = c.opt.stride_y, g.stride_x = c.opt.stride_x, g.pad_y = c.opt.pad_y, g.pad_x = c.opt.pad_x;
    g.groups = c.opt.groups;
    (kernels::conv2d_direct_applies(g) ? direct : gemm) += 1;
  }
  EXPECT_GE(direct, 2);
  EXPECT_GE(gemm, 5);
}

TEST(Conv2d, GradcheckEveryGeometry) {
  for (const auto& c : conv_cases()) {
    SCOPED_TRACE(c.name);
    Rng rng(11);
    std::vector<TensorD> inputs = {random_tensor<double>(c.x, rng), random_tensor<double>(c.w, rng)};
    if (c.bias) inputs.push_back(random_tensor<double>({c.w[0]}, rng));
    const Conv2dOptions opt = c.opt;
    auto result = gradcheck([opt](const std::vector<VariableD>& in) {
      return conv2d(in[0], in[1], in.size() > 2 ? in[2] : VariableD(), opt);
    }, inputs);
    EXPECT_TRUE(result.ok) << result.report;
    EXPECT_GT(result.checked, 0);
  }
}

// Big enough that the forward and backward unfold the image in several tiles, with tile edges inside image rows
// (each tile of 16 channels * 9 taps is limited by the scratch budget), in float as used in training.
TEST(Conv2d, TiledFloatMatchesDirectLoops) {
  Rng rng(3);
  const TensorD x = random_tensor<double>({1, 16, 61, 90}, rng), w = random_tensor<double>({8, 16, 3, 3}, rng);
  const TensorD b = random_tensor<double>({8}, rng);
  const Conv2dOptions opt = Conv2dOptions::square(1, 1);
  Variable vx(x.cast<float>(), true), vw(w.cast<float>(), true), vb(b.cast<float>(), true);
  Variable y = conv2d(vx, vw, vb, opt);
  const TensorD g = random_tensor<double>(y.shape(), rng);
  TensorD expected, expected_gx, expected_gw;
  reference::direct_conv2d(x, w, &b, direct(opt), expected, &g, &expected_gx, &expected_gw);
  y.backward(g.cast<float>());
  EXPECT_LT(reference::max_abs_diff(y.value().cast<double>(), expected), 1e-4);
  EXPECT_LT(reference::max_abs_diff(vx.grad().cast<double>(), expected_gx), 1e-4);
  EXPECT_LT(reference::max_abs_diff(vw.grad().cast<double>(), expected_gw), 5e-3);  // sums of 5490 products
}

TEST(Conv2d, BackwardAccumulatesAndComputesOnlyWhatIsNeeded) {
  Rng rng(5);
  const TensorD x = random_tensor<double>({2, 3, 5, 6}, rng), w = random_tensor<double>({4, 3, 3, 3}, rng);
  VariableD vx(x, true), vw(w, false);
  VariableD y = conv2d(vx, vw, VariableD(), Conv2dOptions::square(1, 1));
  const TensorD g = random_tensor<double>(y.shape(), rng);
  y.backward(g, /*keep_graph=*/true);
  const TensorD once = vx.grad().clone();
  y.backward(g);
  EXPECT_FALSE(vw.grad().defined());
  for (int64_t i = 0; i < once.numel(); ++i) EXPECT_NEAR(vx.grad()[i], 2 * once[i], 1e-12);
}

TEST(Conv2d, ShapeErrorsNameTheOpAndShapes) {
  Variable x(Tensor({1, 3, 8, 8}), true);
  try {
    conv2d(x, Variable(Tensor({4, 2, 3, 3})), Variable(), Conv2dOptions());
    FAIL() << "expected a ShapeError";
  } catch (const ShapeError& e) {
    EXPECT_NE(std::string(e.what()).find("conv2d"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("[4,2,3,3]"), std::string::npos);
  }
  EXPECT_THROW(conv2d(x, Variable(Tensor({4, 3, 9, 9})), Variable(), Conv2dOptions()), ShapeError);
  EXPECT_THROW(conv2d(x, Variable(Tensor({4, 3, 3, 3})), Variable(Tensor({5})), Conv2dOptions()), ShapeError);
  EXPECT_THROW(conv2d(x, Variable(Tensor({4, 3, 3, 3})), Variable(), Conv2dOptions::square(0, 0)), ShapeError);
  EXPECT_THROW(conv2d(x, Variable(Tensor({4, 1, 3, 3})), Variable(), Conv2dOptions::square(1, 0, 1, 2)),
               ShapeError);
}

struct DeconvCase {
  const char* name;
  Shape x, w;
  ConvTranspose2dOptions opt;
  bool bias;
};

const std::vector<DeconvCase>& deconv_cases() {
  static const std::vector<DeconvCase> cases = {
      {"k4_stride2_pad1_bias", {2, 3, 4, 5}, {3, 2, 4, 4}, ConvTranspose2dOptions::square(2, 1), true},
      {"k3_stride2_outpad1", {2, 2, 3, 5}, {2, 3, 3, 3}, ConvTranspose2dOptions::square(2, 1, 1), false},
      {"groups2_stride12", {2, 4, 3, 4}, {4, 1, 3, 2}, {1, 2, 0, 1, 0, 1, 1, 1, 2}, true},
      {"dilation2_outpad_lt_dilation", {2, 2, 4, 3}, {2, 3, 3, 3}, {1, 1, 1, 2, 1, 0, 2, 2, 1}, false},
      {"k1_stride1", {2, 3, 4, 5}, {3, 2, 1, 1}, ConvTranspose2dOptions::square(1, 0), true},
      // channel-wise (groups = C_in = C_out), the public code's mask upsampling: k4, stride 2, pad 1
      {"channelwise_k4_stride2_pad1", {2, 4, 3, 3}, {4, 1, 4, 4}, ConvTranspose2dOptions::square(2, 1, 0, 4), true},
  };
  return cases;
}

DirectConv direct(const ConvTranspose2dOptions& o) {
  return {o.stride_y, o.stride_x, o.pad_y, o.pad_x, o.dilation_y, o.dilation_x, o.groups};
}

TEST(ConvTranspose2d, ForwardMatchesScatterDefinition) {
  Rng rng(17);
  for (const auto& c : deconv_cases()) {
    SCOPED_TRACE(c.name);
    const TensorD x = random_tensor<double>(c.x, rng), w = random_tensor<double>(c.w, rng);
    const TensorD b = random_tensor<double>({c.w[1] * c.opt.groups}, rng);
    VariableD y = conv_transpose2d(VariableD(x), VariableD(w), c.bias ? VariableD(b) : VariableD(), c.opt);
    const TensorD expected = reference::direct_conv_transpose2d(x, w, c.bias ? &b : nullptr, direct(c.opt),
                                                              c.opt.output_pad_y, c.opt.output_pad_x);
    ASSERT_EQ(y.shape(), expected.shape());
    EXPECT_LT(reference::max_abs_diff(y.value(), expected), 1e-12);
  }
}

TEST(ConvTranspose2d, FourByFourStrideTwoDoublesTheSize) {
  Variable x(Tensor({1, 8, 30, 30}));
  Variable y = conv_transpose2d(x, Variable(Tensor({8, 4, 4, 4})), Variable(), ConvTranspose2dOptions::square(2, 1));
  EXPECT_EQ(y.shape(), (Shape{1, 4, 60, 60}));
}

// <conv2d(x, w), y> == <x, conv_transpose2d(y, w)>: the two ops are adjoint for the same weight.
TEST(ConvTranspose2d, IsTheAdjointOfConv2d) {
  Rng rng(23);
  const TensorD x = random_tensor<double>({2, 4, 9, 8}, rng), w = random_tensor<double>({6, 2, 3, 3}, rng);
  const Conv2dOptions opt = Conv2dOptions::square(2, 1, 1, 2);
  VariableD cx = conv2d(VariableD(x), VariableD(w), VariableD(), opt);
  const TensorD y = random_tensor<double>(cx.shape(), rng);
  // Width 8 at stride 2 is one of two widths that give 4 outputs: output padding 1 picks it.
  const ConvTranspose2dOptions topt = {2, 2, 1, 1, 0, 1, 1, 1, 2};
  VariableD ty = conv_transpose2d(VariableD(y), VariableD(w), VariableD(), topt);
  ASSERT_EQ(ty.shape(), x.shape());
  EXPECT_NEAR(reference::dot(cx.value(), y), reference::dot(x, ty.value()), 1e-10);
}

TEST(ConvTranspose2d, GradcheckEveryGeometry) {
  for (const auto& c : deconv_cases()) {
    SCOPED_TRACE(c.name);
    Rng rng(29);
    std::vector<TensorD> inputs = {random_tensor<double>(c.x, rng), random_tensor<double>(c.w, rng)};
    if (c.bias) inputs.push_back(random_tensor<double>({c.w[1] * c.opt.groups}, rng));
    const ConvTranspose2dOptions opt = c.opt;
    auto result = gradcheck([opt](const std::vector<VariableD>& in) {
      return conv_transpose2d(in[0], in[1], in.size() > 2 ? in[2] : VariableD(), opt);
    }, inputs);
    EXPECT_TRUE(result.ok) << result.report;
  }
}

TEST(ConvTranspose2d, ShapeErrors) {
  Variable x(Tensor({1, 3, 4, 4}));
  EXPECT_THROW(conv_transpose2d(x, Variable(Tensor({2, 2, 3, 3})), Variable(), ConvTranspose2dOptions()),
               ShapeError);
  // output padding must be smaller than the stride
  EXPECT_THROW(conv_transpose2d(x, Variable(Tensor({3, 2, 3, 3})), Variable(),
                                ConvTranspose2dOptions::square(2, 1, 2)),
               ShapeError);
}

}  // namespace
}  // namespace affctx
