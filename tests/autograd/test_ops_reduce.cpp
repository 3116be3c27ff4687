// Sums and means: values, keepdim, negative and middle axes, gradients, errors.
#include "op_test_util.h"

namespace affctx {
namespace {

using testing::gradcheck_passes;
using testing::random_tensor;
using testing::throws_shape_error;

TensorD iota(const Shape& shape) {
  TensorD t(shape);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = static_cast<double>(i);
  return t;
}

TEST(Reduce, SumAndMeanOfAll) {
  VariableD x(iota({2, 3, 4}));  // 0 + ... + 23 = 276
  EXPECT_EQ(sum(x).shape(), Shape{});
  EXPECT_DOUBLE_EQ(sum(x).item(), 276);
  EXPECT_DOUBLE_EQ(mean(x).item(), 11.5);
}

TEST(Reduce, AlongAxesWithAndWithoutKeepdim) {
  VariableD x(iota({2, 3, 4}));
  const TensorD s1 = sum(x, {1}).value();  // middle axis
  ASSERT_EQ(s1.shape(), (Shape{2, 4}));
  EXPECT_DOUBLE_EQ(s1[0], 0 + 4 + 8);
  EXPECT_DOUBLE_EQ(s1[7], 15 + 19 + 23);
  const TensorD s1k = sum(x, {1}, true).value();
  ASSERT_EQ(s1k.shape(), (Shape{2, 1, 4}));
  EXPECT_DOUBLE_EQ(s1k[7], 15 + 19 + 23);
  const TensorD m = mean(x, {-1, 0}).value();  // negative axes, given out of order
  ASSERT_EQ(m.shape(), (Shape{3}));
  EXPECT_DOUBLE_EQ(m[0], (0 + 1 + 2 + 3 + 12 + 13 + 14 + 15) / 8.0);
  const TensorD mk = mean(x, {0, 2}, true).value();
  ASSERT_EQ(mk.shape(), (Shape{1, 3, 1}));
  EXPECT_DOUBLE_EQ(mk[2], (8 + 9 + 10 + 11 + 20 + 21 + 22 + 23) / 8.0);
  EXPECT_EQ(sum(x, {0, 1, 2}).shape(), Shape{});
  EXPECT_DOUBLE_EQ(sum(x, {0, 1, 2}).item(), 276);
  // A reduced axis of size 1 still disappears without keepdim.
  EXPECT_EQ(sum(VariableD(iota({3, 1, 2})), {1}).shape(), (Shape{3, 2}));
}

TEST(Reduce, Gradients) {
  Rng rng(11);
  const TensorD x = random_tensor({3, 4, 5}, rng);
  using V = std::vector<VariableD>;
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return sum(v[0]); }, {x}));
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return mean(v[0]); }, {x}));
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return sum(v[0], {1}); }, {x}));
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return sum(v[0], {-1}, true); }, {x}));
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return mean(v[0], {0, -1}); }, {x}));
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return mean(v[0], {1}, true); }, {x}));
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return sum(v[0], {0, 2}, true); }, {x}));
}

TEST(Reduce, MeanBackwardIsUniform) {
  VariableD x(TensorD({2, 5}, 1.0), true);
  mean(x).backward();
  for (int64_t i = 0; i < 10; ++i) EXPECT_DOUBLE_EQ(x.grad()[i], 0.1);
}

TEST(Reduce, LargeSumIsAccurateInFloat) {
  // A million floats summed in a double accumulator: no drift.
  Variable x(Tensor({1000, 1000}, 0.1f));
  EXPECT_NEAR(sum(x).item(), 1e5, 1.0);
  const Tensor cols = sum(x, {0}).value();
  EXPECT_NEAR(cols[17], 100.0, 1e-3);
}

TEST(Reduce, ShapeErrorsNameTheOp) {
  VariableD x(TensorD({2, 3}));
  EXPECT_TRUE(throws_shape_error([&] { sum(x, {2}); }, "sum"));
  EXPECT_TRUE(throws_shape_error([&] { mean(x, {-3}); }, "mean"));
  EXPECT_TRUE(throws_shape_error([&] { sum(x, {1, -1}); }, "sum"));
}

}  // namespace
}  // namespace affctx
