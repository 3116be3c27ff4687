// The opt-in FLOP counter: each heavy op adds 2 x its multiply-adds to the innermost live FlopScope of its thread,
// nested scopes add up into their parents, and nothing is counted without a scope or by a backward pass.
#include <gtest/gtest.h>

#include <thread>

#include "autograd/flops.h"
#include "autograd/ops.h"

namespace affctx {
namespace {

Variable filled(const Shape& shape, bool grad = false) { return Variable(Tensor(shape, 0.5f), grad); }

TEST(Flops, Conv2dCountsTwicePerMultiplyAdd) {
  const Variable x = filled({2, 6, 9, 11}), w = filled({8, 3, 3, 3}), b = filled({8});
  FlopScope scope;
  const Variable y = conv2d(x, w, b, Conv2dOptions::square(2, 1, 1, /*groups=*/2));  // -> [2, 8, 5, 6]
  ASSERT_EQ(y.shape(), (Shape{2, 8, 5, 6}));
  EXPECT_DOUBLE_EQ(scope.total(), 2.0 * 2 * 8 * 5 * 6 * 3 * 3 * 3);
}

TEST(Flops, ConvTranspose2dCountsPerInputPixel) {
  const Variable x = filled({1, 4, 7, 7}), w = filled({4, 5, 4, 4});
  FlopScope scope;
  conv_transpose2d(x, w, Variable(), ConvTranspose2dOptions::square(2, 1));
  EXPECT_DOUBLE_EQ(scope.total(), 2.0 * 4 * 7 * 7 * 5 * 4 * 4);
}

TEST(Flops, LinearMatmulAndBmm) {
  FlopScope scope;
  linear(filled({3, 10}), filled({4, 10}), filled({4}));
  EXPECT_DOUBLE_EQ(scope.total(), 2.0 * 3 * 10 * 4);
  matmul(filled({5, 6}), filled({6, 7}));
  EXPECT_DOUBLE_EQ(scope.total(), 2.0 * 3 * 10 * 4 + 2.0 * 5 * 6 * 7);
  bmm(filled({2, 5, 6}), filled({2, 6, 3}));
  EXPECT_DOUBLE_EQ(scope.total(), 2.0 * 3 * 10 * 4 + 2.0 * 5 * 6 * 7 + 2.0 * 2 * 5 * 6 * 3);
}

TEST(Flops, NestedScopesAddIntoTheirParent) {
  FlopScope outer;
  matmul(filled({2, 2}), filled({2, 2}));  // 16
  {
    FlopScope inner;
    matmul(filled({4, 4}), filled({4, 4}));  // 128
    EXPECT_DOUBLE_EQ(inner.total(), 128.0);
    EXPECT_DOUBLE_EQ(outer.total(), 16.0);  // not yet: the inner scope is still open
  }
  EXPECT_DOUBLE_EQ(outer.total(), 144.0);
}

TEST(Flops, NothingWithoutAScopeNorFromBackwardNorFromOtherThreads) {
  const Variable a = filled({8, 8}, true), b = filled({8, 8}, true);
  const Variable y = matmul(a, b);  // no scope: not counted anywhere
  FlopScope scope;
  sum(y).backward();  // backward runs kernels, not ops: not counted
  std::thread([] { matmul(filled({8, 8}), filled({8, 8})); }).join();  // another thread's ops
  EXPECT_DOUBLE_EQ(scope.total(), 0.0);
  EXPECT_TRUE(a.grad().defined());
}

}  // namespace
}  // namespace affctx
