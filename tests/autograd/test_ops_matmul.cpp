// matmul, bmm, linear: values against direct sums, gradients against finite differences.
#include <gtest/gtest.h>

#include "autograd/gradcheck.h"
#include "autograd/ops.h"
#include "tests/autograd/conv_test_util.h"

namespace affctx {
namespace {

using reference::random_tensor;

TensorD direct_matmul(const TensorD& a, const TensorD& b) {
  const int64_t m = a.size(0), k = a.size(1), n = b.size(1);
  TensorD out({m, n});
  for (int64_t i = 0; i < m; ++i)
    for (int64_t j = 0; j < n; ++j)
      for (int64_t l = 0; l < k; ++l) out[i * n + j] += a[i * k + l] * b[l * n + j];
  return out;
}

TEST(Matmul, ForwardMatchesDirectSumsAndGradchecks) {
  Rng rng(1);
  const TensorD a = random_tensor<double>({5, 7}, rng), b = random_tensor<double>({7, 3}, rng);
  EXPECT_LT(reference::max_abs_diff(matmul(VariableD(a), VariableD(b)).value(), direct_matmul(a, b)), 1e-12);
  auto result = gradcheck([](const std::vector<VariableD>& in) { return matmul(in[0], in[1]); }, {a, b});
  EXPECT_TRUE(result.ok) << result.report;
}

TEST(Matmul, ShapeMismatchNamesTheShapes) {
  try {
    matmul(Variable(Tensor({2, 3})), Variable(Tensor({4, 5})));
    FAIL() << "expected a ShapeError";
  } catch (const ShapeError& e) {
    EXPECT_NE(std::string(e.what()).find("[2,3]"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("[4,5]"), std::string::npos);
  }
}

TEST(Bmm, EachBatchIsAMatmulAndGradchecks) {
  Rng rng(2);
  const TensorD a = random_tensor<double>({3, 4, 5}, rng), b = random_tensor<double>({3, 5, 2}, rng);
  VariableD y = bmm(VariableD(a), VariableD(b));
  ASSERT_EQ(y.shape(), (Shape{3, 4, 2}));
  for (int64_t i = 0; i < 3; ++i) {
    const TensorD ai = TensorD::from_data({4, 5}, a.data() + i * 20, 20);
    const TensorD bi = TensorD::from_data({5, 2}, b.data() + i * 10, 10);
    const TensorD yi = TensorD::from_data({4, 2}, y.value().data() + i * 8, 8);
    EXPECT_LT(reference::max_abs_diff(yi, direct_matmul(ai, bi)), 1e-12);
  }
  auto result = gradcheck([](const std::vector<VariableD>& in) { return bmm(in[0], in[1]); }, {a, b});
  EXPECT_TRUE(result.ok) << result.report;
  EXPECT_THROW(bmm(Variable(Tensor({2, 3, 4})), Variable(Tensor({3, 4, 2}))), ShapeError);
}

TEST(Linear, MatchesXWTransposePlusBiasAndGradchecks) {
  Rng rng(3);
  const TensorD x = random_tensor<double>({5, 7}, rng), w = random_tensor<double>({3, 7}, rng);
  const TensorD b = random_tensor<double>({3}, rng);
  VariableD y = linear(VariableD(x), VariableD(w), VariableD(b));
  for (int64_t r = 0; r < 5; ++r)
    for (int64_t o = 0; o < 3; ++o) {
      double s = b[o];
      for (int64_t i = 0; i < 7; ++i) s += x[r * 7 + i] * w[o * 7 + i];
      EXPECT_NEAR(y.value()[r * 3 + o], s, 1e-12);
    }
  auto with_bias = gradcheck([](const std::vector<VariableD>& in) { return linear(in[0], in[1], in[2]); },
                             {x, w, b});
  EXPECT_TRUE(with_bias.ok) << with_bias.report;
  auto without = gradcheck([](const std::vector<VariableD>& in) { return linear(in[0], in[1], VariableD()); },
                           {x, w});
  EXPECT_TRUE(without.ok) << without.report;
  EXPECT_THROW(linear(Variable(Tensor({5, 7})), Variable(Tensor({3, 7})), Variable(Tensor({4}))), ShapeError);
}

TEST(Linear, OnlyTheNeededGradientsAreComputed) {
  Rng rng(4);
  VariableD x(random_tensor<double>({2, 3}, rng), false), w(random_tensor<double>({4, 3}, rng), true);
  VariableD y = linear(x, w, VariableD());
  y.backward(TensorD({2, 4}, 1.0));
  EXPECT_FALSE(x.grad().defined());
  ASSERT_TRUE(w.grad().defined());
  EXPECT_NEAR(w.grad()[0], x.value()[0] + x.value()[3], 1e-12);
}

}  // namespace
}  // namespace affctx
