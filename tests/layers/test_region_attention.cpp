// Region self-attention: gradient check of both alpha forms, and the identity at alpha = 0.
#include <gtest/gtest.h>

#include "autograd/gradcheck.h"
#include "autograd/init.h"
#include "layers/region_attention.h"

namespace affctx {
namespace {

TensorD random_tensor(const Shape& shape, Rng& rng, double scale = 1.0) {
  TensorD t(shape);
  init::uniform(t, rng, -scale, scale);
  return t;
}

// a [R=2, C=8, u=3, v=4] (non-square region), C/8 = 1 query/key channel.
std::vector<TensorD> attention_inputs(const Shape& alpha_shape, Rng& rng) {
  return {random_tensor({2, 8, 3, 4}, rng), random_tensor({1, 8, 1, 1}, rng), random_tensor({1}, rng),
          random_tensor({1, 8, 1, 1}, rng), random_tensor({1}, rng), random_tensor({8, 8, 1, 1}, rng, 0.5),
          random_tensor({8}, rng), random_tensor(alpha_shape, rng)};
}

VariableD attention_of(const std::vector<VariableD>& v) {
  return region_attention<double>(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]);
}

TEST(RegionAttention, GradcheckScalarAlpha) {
  Rng rng(3);
  const GradcheckResult r = gradcheck(attention_of, attention_inputs({1}, rng));
  EXPECT_TRUE(r.ok) << r.report;
  EXPECT_EQ(r.checked, 283);  // every element of the 8 inputs
}

TEST(RegionAttention, GradcheckPerChannelAlpha) {
  Rng rng(4);
  const GradcheckResult r = gradcheck(attention_of, attention_inputs({1, 8, 1, 1}, rng));
  EXPECT_TRUE(r.ok) << r.report;
}

VariableD attention_code_axis_of(const std::vector<VariableD>& v) {
  return region_attention<double>(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], /*code_softmax_axis=*/true);
}

TEST(RegionAttention, GradcheckThePublicCodesSoftmaxAxis) {
  Rng rng(6);
  const GradcheckResult r = gradcheck(attention_code_axis_of, attention_inputs({1, 8, 1, 1}, rng));
  EXPECT_TRUE(r.ok) << r.report;
}

// With V = identity and alpha = 1, the code's weights sum to 1 over the outputs j: summed over the region's
// outputs, the attended part gives back the sum of the inputs (and is not a convex combination per output).
TEST(RegionAttention, ThePublicCodesAxisNormalisesOverTheOutputs) {
  Rng rng(7);
  auto inputs = attention_inputs({1}, rng);
  inputs[5].zero();
  for (int c = 0; c < 8; ++c) inputs[5][c * 8 + c] = 1.0;
  inputs[6].zero();
  inputs[7].fill(1.0);
  std::vector<VariableD> vars;
  for (auto& t : inputs) vars.emplace_back(t, false);
  const TensorD out = attention_code_axis_of(vars).value();
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 8; ++c) {
      double in_sum = 0, attended_sum = 0;
      for (int p = 0; p < 12; ++p) {
        const int64_t idx = (r * 8 + c) * 12 + p;
        in_sum += inputs[0][idx];
        attended_sum += out[idx] - inputs[0][idx];
      }
      EXPECT_NEAR(attended_sum, in_sum, 1e-12);
    }
}

TEST(RegionAttention, ZeroAlphaIsIdentityAndWeightsSumToOne) {
  Rng rng(5);
  auto inputs = attention_inputs({1}, rng);
  inputs[7].zero();
  std::vector<VariableD> vars;
  for (auto& t : inputs) vars.emplace_back(t, false);
  const TensorD out = attention_of(vars).value();
  for (int64_t i = 0; i < out.numel(); ++i) EXPECT_DOUBLE_EQ(out[i], inputs[0][i]);

  // With V = identity (1x1 conv weight I, bias 0) and alpha = 1, B - A = sum_i w_ji A_i is a convex combination
  // of the region's pixels: each output lies within the min/max of its channel.
  inputs[5].zero();
  for (int c = 0; c < 8; ++c) inputs[5][c * 8 + c] = 1.0;
  inputs[6].zero();
  inputs[7].fill(1.0);
  std::vector<VariableD> vars2;
  for (auto& t : inputs) vars2.emplace_back(t, false);
  const TensorD out2 = attention_of(vars2).value();
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 8; ++c) {
      double lo = 1e9, hi = -1e9;
      for (int p = 0; p < 12; ++p) {
        const double v = inputs[0][(r * 8 + c) * 12 + p];
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      for (int p = 0; p < 12; ++p) {
        const int64_t idx = (r * 8 + c) * 12 + p;
        const double attended = out2[idx] - inputs[0][idx];
        EXPECT_GE(attended, lo - 1e-12);
        EXPECT_LE(attended, hi + 1e-12);
      }
    }
}

}  // namespace
}  // namespace affctx
