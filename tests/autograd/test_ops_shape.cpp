// Shape ops: reshape views, permute/transpose, slice with steps, concat of several parts, index_select repeats.
#include "op_test_util.h"

namespace affctx {
namespace {

using testing::gradcheck_passes;
using testing::random_tensor;
using testing::throws_shape_error;
using V = std::vector<VariableD>;

TensorD iota(const Shape& shape) {
  TensorD t(shape);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = static_cast<double>(i);
  return t;
}

TEST(Reshape, IsAViewAndInfersMinusOne) {
  VariableD x(iota({2, 3, 4}));
  VariableD y = reshape(x, {4, -1});
  EXPECT_EQ(y.shape(), (Shape{4, 6}));
  EXPECT_EQ(y.value().data(), x.value().data());
  Rng rng(1);
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return reshape(v[0], {5, 3}); }, {random_tensor({3, 5}, rng)}));
  EXPECT_TRUE(throws_shape_error([&] { reshape(x, {5, 5}); }, "reshape"));
}

TEST(Reshape, TwoViewsOfOneInputAccumulateIntoOneGradient) {
  // Both backward gradients are views of upstream storage; accumulating the second must not write into it.
  VariableD x(iota({2, 3}), true);
  VariableD y = add(reshape(x, {6}), reshape(mul_scalar(reshape(x, {3, 2}), 2.0), {6}));
  sum(y).backward();
  for (int64_t i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(x.grad()[i], 3.0);
}

TEST(Permute, MovesElements) {
  VariableD x(iota({2, 3, 4}));
  const TensorD y = permute(x, {2, 0, 1}).value();  // y[k][i][j] = x[i][j][k]
  ASSERT_EQ(y.shape(), (Shape{4, 2, 3}));
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(y[(k * 2 + i) * 3 + j], x.value()[(i * 3 + j) * 4 + k]);
  const TensorD t = transpose(x, -1, 0).value();  // [4, 3, 2]
  ASSERT_EQ(t.shape(), (Shape{4, 3, 2}));
  EXPECT_DOUBLE_EQ(t[(3 * 3 + 1) * 2 + 1], x.value()[(1 * 3 + 1) * 4 + 3]);
}

TEST(Permute, Gradients) {
  Rng rng(2);
  const TensorD x = random_tensor({2, 3, 4, 5}, rng);
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return permute(v[0], {0, 2, 3, 1}); }, {x}));
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return permute(v[0], {3, -2, 0, 1}); }, {x}));
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return transpose(v[0], 1, -1); }, {x}));
}

TEST(Permute, BadDimsNameTheOp) {
  VariableD x(TensorD({2, 3, 4}));
  EXPECT_TRUE(throws_shape_error([&] { permute(x, {0, 1}); }, "permute"));
  EXPECT_TRUE(throws_shape_error([&] { permute(x, {0, 1, 1}); }, "permute"));
  EXPECT_TRUE(throws_shape_error([&] { permute(x, {0, 1, 3}); }, "permute"));
  EXPECT_TRUE(throws_shape_error([&] { transpose(x, 0, 5); }, "transpose"));
}

TEST(Slice, StepsAndNegativeBounds) {
  VariableD x(iota({2, 7, 3}));
  const TensorD s = slice(x, 1, 1, 6, 2).value();  // rows 1, 3, 5
  ASSERT_EQ(s.shape(), (Shape{2, 3, 3}));
  EXPECT_DOUBLE_EQ(s[0], 3);                      // x[0][1][0]
  EXPECT_DOUBLE_EQ(s[(1 * 3 + 2) * 3 + 1], 37);   // x[1][5][1] = 21 + 15 + 1
  const TensorD tail = slice(x, -2, -3, 100).value();  // rows 4, 5, 6; end clamped
  ASSERT_EQ(tail.shape(), (Shape{2, 3, 3}));
  EXPECT_DOUBLE_EQ(tail[0], 12);
  EXPECT_EQ(slice(x, 1, 7, 9).shape(), (Shape{2, 0, 3}));  // empty
  EXPECT_EQ(slice(x, 1, 0, 7, 3).shape(), (Shape{2, 3, 3}));  // 0, 3, 6
}

TEST(Slice, Gradients) {
  Rng rng(3);
  const TensorD x = random_tensor({3, 8, 5}, rng);
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return slice(v[0], 1, 1, 8, 3); }, {x}));
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return slice(v[0], -1, 0, 5, 2); }, {x}));
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return slice(v[0], 0, -2, 3); }, {x}));
}

TEST(Slice, BadArgumentsNameTheOp) {
  VariableD x(TensorD({2, 7}));
  EXPECT_TRUE(throws_shape_error([&] { slice(x, 1, 0, 3, 0); }, "slice"));
  EXPECT_TRUE(throws_shape_error([&] { slice(x, 1, 8, 9); }, "slice"));
  EXPECT_TRUE(throws_shape_error([&] { slice(x, 2, 0, 1); }, "slice"));
}

TEST(Concat, ThreePartsOnAMiddleAxis) {
  VariableD a(iota({2, 1, 3})), b(iota({2, 2, 3})), c(iota({2, 3, 3}));
  const TensorD y = concat<double>({a, b, c}, 1).value();
  ASSERT_EQ(y.shape(), (Shape{2, 6, 3}));
  EXPECT_DOUBLE_EQ(y[(1 * 6 + 0) * 3 + 2], a.value()[(1 * 1 + 0) * 3 + 2]);
  EXPECT_DOUBLE_EQ(y[(1 * 6 + 2) * 3 + 1], b.value()[(1 * 2 + 1) * 3 + 1]);
  EXPECT_DOUBLE_EQ(y[(0 * 6 + 5) * 3 + 0], c.value()[(0 * 3 + 2) * 3 + 0]);
  Rng rng(4);
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return concat<double>({v[0], v[1], v[2]}, -2); },
                               {random_tensor({2, 1, 3}, rng), random_tensor({2, 4, 3}, rng),
                                random_tensor({2, 2, 3}, rng)}));
  // Only the parts that need a gradient get one.
  VariableD p(TensorD({2, 2}, 1.0), true), q(TensorD({2, 3}, 1.0), false);
  sum(concat<double>({p, q}, 1)).backward();
  EXPECT_TRUE(p.grad().defined());
  EXPECT_FALSE(q.grad().defined());
}

TEST(Concat, MismatchNamesTheOp) {
  VariableD a(TensorD({2, 3})), b(TensorD({3, 3})), c(TensorD({2, 3, 1}));
  EXPECT_TRUE(throws_shape_error([&] { concat<double>({a, b}, 1); }, "concat"));
  EXPECT_TRUE(throws_shape_error([&] { concat<double>({a, c}, 0); }, "concat"));
  EXPECT_TRUE(throws_shape_error([&] { concat<double>({}, 0); }, "concat"));
}

TEST(IndexSelect, RepeatedIndicesAddUp) {
  VariableD x(iota({2, 4, 3}), true);
  VariableD y = index_select(x, 1, {3, 0, 3, 3});
  ASSERT_EQ(y.shape(), (Shape{2, 4, 3}));
  EXPECT_DOUBLE_EQ(y.value()[0], 9);
  EXPECT_DOUBLE_EQ(y.value()[(1 * 4 + 1) * 3 + 2], 14);
  sum(y).backward();
  EXPECT_DOUBLE_EQ(x.grad()[3 * 3], 3.0);  // row 3 picked three times
  EXPECT_DOUBLE_EQ(x.grad()[0], 1.0);
  EXPECT_DOUBLE_EQ(x.grad()[1 * 3], 0.0);
  Rng rng(5);
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return index_select(v[0], -1, {4, 1, 1, 0, 4, 2}); },
                               {random_tensor({3, 2, 5}, rng)}));
  EXPECT_TRUE(gradcheck_passes([](const V& v) { return index_select(v[0], 0, {2, 2, 0}); },
                               {random_tensor({3, 2, 5}, rng)}));
  EXPECT_TRUE(throws_shape_error([&] { index_select(x, 1, {4}); }, "index_select"));
  EXPECT_TRUE(throws_shape_error([&] { index_select(x, 1, {-1}); }, "index_select"));
}

}  // namespace
}  // namespace affctx
