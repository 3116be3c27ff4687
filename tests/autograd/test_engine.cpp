// The engine's contracts: accumulation, shared sub-expressions, deep graphs, graph release.
#include <gtest/gtest.h>

#include "autograd/variable.h"

namespace affctx {
namespace {

// y = x * c, written against the engine directly so these tests do not depend on any op file.
VariableD scale(const VariableD& x, double c) {
  TensorD out = x.value().clone();
  for (int64_t i = 0; i < out.numel(); ++i) out[i] *= c;
  return make_result<double>(out, {x}, [c](const TensorD& g, GradSink<double>& sink) {
    TensorD gx = g.clone();
    for (int64_t i = 0; i < gx.numel(); ++i) gx[i] *= c;
    sink.add(0, gx);
  }, "scale");
}

VariableD plus(const VariableD& a, const VariableD& b) {
  TensorD out = a.value().clone();
  out.add_(b.value());
  return make_result<double>(out, {a, b}, [](const TensorD& g, GradSink<double>& sink) {
    sink.add(0, g);
    sink.add(1, g);
  }, "plus");
}

TEST(Engine, BackwardAccumulatesIntoLeafGradients) {
  VariableD x(TensorD({3}, 1.0), true);
  scale(x, 2.0).backward(TensorD({3}, 1.0));
  scale(x, 5.0).backward(TensorD({3}, 1.0));
  EXPECT_DOUBLE_EQ(x.grad()[0], 7.0);
  EXPECT_DOUBLE_EQ(x.grad()[2], 7.0);
}

TEST(Engine, DiamondGraphGetsBothPaths) {
  VariableD x(TensorD({2}, 1.0), true);
  VariableD a = scale(x, 3.0);
  VariableD y = plus(scale(a, 2.0), scale(a, 4.0));  // y = 18 x
  y.backward(TensorD({2}, 1.0));
  EXPECT_DOUBLE_EQ(x.grad()[0], 18.0);
  EXPECT_DOUBLE_EQ(x.grad()[1], 18.0);
}

TEST(Engine, SameInputTwiceDoesNotAliasGradients) {
  VariableD x(TensorD({2}, 1.0), true);
  plus(x, x).backward(TensorD({2}, 1.0));
  EXPECT_DOUBLE_EQ(x.grad()[0], 2.0);
}

TEST(Engine, DeepChainRunsAndDestroysWithoutRecursion) {
  VariableD x(TensorD({1}, 1.0), true);
  {
    VariableD y = x;
    for (int i = 0; i < 10000; ++i) y = scale(y, 1.0);
    y.backward(TensorD({1}, 1.0));
  }
  EXPECT_DOUBLE_EQ(x.grad()[0], 1.0);
  {
    // Destroyed without backward: ~Node must not recurse either.
    VariableD y = x;
    for (int i = 0; i < 200000; ++i) y = scale(y, 1.0);
  }
  SUCCEED();
}

TEST(Engine, GraphIsReleasedAfterBackward) {
  VariableD x(TensorD({4}, 1.0), true);
  VariableD y = scale(scale(x, 2.0), 2.0);
  std::weak_ptr<VarImpl<double>> inner = y.impl()->grad_fn->inputs[0];
  y.backward(TensorD({4}, 1.0));
  EXPECT_TRUE(inner.expired());
  EXPECT_THROW(y.backward(TensorD({4}, 1.0)), std::logic_error);
}

TEST(Engine, KeepGraphAllowsSecondBackward) {
  VariableD x(TensorD({1}, 1.0), true);
  VariableD y = scale(x, 3.0);
  y.backward(TensorD({1}, 1.0), /*keep_graph=*/true);
  y.backward(TensorD({1}, 1.0));
  EXPECT_DOUBLE_EQ(x.grad()[0], 6.0);
}

TEST(Engine, NoGradGuardRecordsNothing) {
  VariableD x(TensorD({1}, 1.0), true);
  NoGradGuard guard;
  VariableD y = scale(x, 3.0);
  EXPECT_FALSE(y.requires_grad());
  EXPECT_TRUE(y.is_leaf());
}

TEST(Engine, WrongGradientShapeNamesTheOp) {
  VariableD x(TensorD({3}, 1.0), true);
  VariableD y = make_result<double>(x.value().clone(), {x}, [](const TensorD&, GradSink<double>& sink) {
    sink.add(0, TensorD({2}));
  }, "broken_op");
  try {
    y.backward(TensorD({3}, 1.0));
    FAIL() << "expected a ShapeError";
  } catch (const ShapeError& e) {
    EXPECT_NE(std::string(e.what()).find("broken_op"), std::string::npos);
  }
}

}  // namespace
}  // namespace affctx
