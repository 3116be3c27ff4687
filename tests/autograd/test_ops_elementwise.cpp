// Elementwise ops and broadcasting: forward values against a naive reference, gradients in double, errors.
#include <cmath>
#include <functional>

#include "op_test_util.h"

namespace affctx {
namespace {

using testing::away_from_zero;
using testing::gradcheck_passes;
using testing::max_abs_diff;
using testing::random_tensor;
using testing::throws_shape_error;

// out[idx] = f(a[idx broadcast], b[idx broadcast]), by explicit multi-indices: the slow, obvious reference.
TensorD naive_broadcast(const TensorD& a, const TensorD& b, const std::function<double(double, double)>& f) {
  const Shape os = broadcast_shapes(a.shape(), b.shape(), "test");
  const int rank = static_cast<int>(os.size());
  auto offset = [&](const Shape& s, const std::vector<int64_t>& idx) {
    int64_t off = 0;
    const int shift = rank - static_cast<int>(s.size());
    for (int d = 0; d < static_cast<int>(s.size()); ++d) off = off * s[d] + (s[d] == 1 ? 0 : idx[d + shift]);
    return off;
  };
  TensorD out(os);
  std::vector<int64_t> idx(rank, 0);
  for (int64_t i = 0; i < out.numel(); ++i) {
    int64_t rest = i;
    for (int d = rank - 1; d >= 0; --d) {
      idx[d] = rest % os[d];
      rest /= os[d];
    }
    out[i] = f(a[offset(a.shape(), idx)], b[offset(b.shape(), idx)]);
  }
  return out;
}

TEST(Broadcast, ShapesFollowNumPy) {
  EXPECT_EQ(broadcast_shapes({3, 1, 5}, {4, 5}, "t"), (Shape{3, 4, 5}));
  EXPECT_EQ(broadcast_shapes({}, {2, 3}, "t"), (Shape{2, 3}));
  EXPECT_EQ(broadcast_shapes({2, 1}, {1, 7}, "t"), (Shape{2, 7}));
  EXPECT_TRUE(throws_shape_error([] { broadcast_shapes({2, 3}, {4}, "myop"); }, "myop"));
}

// Operand pairs that reach every loop: same shape, block on either side (bias, middle axes, scalar), general.
const std::vector<std::pair<Shape, Shape>> kPairs = {
    {{3, 5}, {3, 5}},          {{4, 5}, {5}},            {{5}, {4, 5}},           {{2, 3, 4, 5}, {1, 3, 1, 1}},
    {{1, 3, 1, 1}, {2, 3, 4, 5}}, {{2, 3, 4}, {3, 1}},   {{2, 1, 4}, {2, 3, 4}},  {{3, 1, 5}, {4, 1}},
    {{}, {3, 4}},              {{3, 4}, {1}},            {{2, 1, 3}, {1, 4, 1}},
    {{2, 3, 4, 5}, {2, 1, 4, 5}}, {{1, 1, 4, 5}, {2, 3, 4, 5}}, {{2, 3, 1, 5}, {3, 4, 1}},
};

TEST(Broadcast, ForwardMatchesNaiveReferenceOnEveryPath) {
  Rng rng(1);
  for (const auto& [sa, sb] : kPairs) {
    const TensorD a = random_tensor(sa, rng), b = away_from_zero(sb, rng, 0.5, 1.5);
    VariableD va(a), vb(b);
    EXPECT_LT(max_abs_diff(add(va, vb).value(), naive_broadcast(a, b, std::plus<double>())), 1e-15);
    EXPECT_LT(max_abs_diff(sub(va, vb).value(), naive_broadcast(a, b, std::minus<double>())), 1e-15);
    EXPECT_LT(max_abs_diff(mul(va, vb).value(), naive_broadcast(a, b, std::multiplies<double>())), 1e-15);
    EXPECT_LT(max_abs_diff(div(va, vb).value(), naive_broadcast(a, b, std::divides<double>())), 1e-15);
  }
}

TEST(Broadcast, ParallelPathsMatchNaiveReference) {
  // Above the threading threshold: bias block, scalar block and the general strided loop.
  Rng rng(2);
  const std::vector<std::pair<Shape, Shape>> big = {
      {{2, 16, 40, 40}, {1, 16, 1, 1}}, {{}, {2, 16, 40, 40}}, {{64, 1, 600}, {1, 64, 1}}, {{64, 600}, {64, 600}},
      {{2, 16, 40, 40}, {2, 1, 40, 40}}, {{1, 1, 40, 40}, {2, 16, 40, 40}}};
  for (const auto& [sa, sb] : big) {
    const TensorD a = random_tensor(sa, rng), b = random_tensor(sb, rng);
    EXPECT_LT(max_abs_diff(mul(VariableD(a), VariableD(b)).value(), naive_broadcast(a, b, std::multiplies<double>())),
              1e-15);
  }
}

TEST(Broadcast, SumToShapeIsTheAdjointOfBroadcastTo) {
  // <broadcast_to(x), g> == <x, sum_to_shape(g)> for every pair of shapes.
  Rng rng(3);
  for (const auto& [small, big] : std::vector<std::pair<Shape, Shape>>{
           {{5}, {4, 5}}, {{1, 3, 1, 1}, {2, 3, 4, 5}}, {{3, 1}, {2, 3, 4}}, {{}, {3, 4}}, {{2, 1, 4}, {2, 3, 4}},
           {{4, 1}, {3, 4, 5}}, {{1, 16, 1, 1}, {2, 16, 40, 40}}, {{1, 64, 1}, {64, 64, 600}},
           {{2, 1, 4, 5}, {2, 3, 4, 5}}, {{3, 1, 5}, {2, 3, 4, 5}}}) {
    const TensorD x = random_tensor(small, rng), g = random_tensor(big, rng);
    const TensorD bx = broadcast_to(x, big), sg = sum_to_shape(g, small);
    ASSERT_EQ(bx.shape(), big);
    ASSERT_EQ(sg.shape(), small);
    double lhs = 0, rhs = 0;
    for (int64_t i = 0; i < g.numel(); ++i) lhs += bx[i] * g[i];
    for (int64_t i = 0; i < x.numel(); ++i) rhs += x[i] * sg[i];
    EXPECT_NEAR(lhs, rhs, 1e-9 * (1 + std::abs(lhs))) << shape_str(small) << " -> " << shape_str(big);
  }
  EXPECT_TRUE(throws_shape_error([] { sum_to_shape(TensorD({2, 3}), {4}); }, "sum_to_shape"));
  EXPECT_TRUE(throws_shape_error([] { broadcast_to(TensorD({2, 3}), {3}); }, "broadcast_to"));
}

TEST(Elementwise, ForwardValues) {
  VariableD a(TensorD::from_data({2, 3}, std::vector<double>{1, 2, 3, 4, 5, 6}.data(), 6));
  VariableD b(TensorD::from_data({3}, std::vector<double>{10, 20, 30}.data(), 3));
  const TensorD s = add(a, b).value();
  EXPECT_DOUBLE_EQ(s[0], 11);
  EXPECT_DOUBLE_EQ(s[5], 36);
  EXPECT_DOUBLE_EQ(sub(b, a).value()[4], 15);
  EXPECT_DOUBLE_EQ(mul(a, b).value()[3], 40);
  EXPECT_DOUBLE_EQ(div(a, b).value()[2], 0.1);
  EXPECT_DOUBLE_EQ(add_scalar(a, 0.5).value()[1], 2.5);
  EXPECT_DOUBLE_EQ(mul_scalar(a, -2).value()[1], -4);
  EXPECT_DOUBLE_EQ(neg(a).value()[0], -1);
  EXPECT_DOUBLE_EQ(exp(a).value()[0], std::exp(1.0));
  EXPECT_DOUBLE_EQ(log(a).value()[1], std::log(2.0));
  EXPECT_DOUBLE_EQ(sqrt(a).value()[3], 2.0);
  EXPECT_DOUBLE_EQ(relu(neg(a)).value()[0], 0.0);
  EXPECT_DOUBLE_EQ(relu(a).value()[2], 3.0);
  EXPECT_DOUBLE_EQ(sigmoid(VariableD(TensorD::scalar(0))).item(), 0.5);
  // Far in either tail sigmoid saturates without overflowing to NaN.
  EXPECT_DOUBLE_EQ(sigmoid(VariableD(TensorD::scalar(-1000))).item(), 0.0);
  EXPECT_DOUBLE_EQ(sigmoid(VariableD(TensorD::scalar(1000))).item(), 1.0);
  EXPECT_FALSE(std::isnan(sigmoid(Variable(Tensor::scalar(-100.f))).item()));
}

TEST(Elementwise, BinaryGradientsOnEveryBroadcastPath) {
  Rng rng(4);
  for (const auto& [sa, sb] : kPairs) {
    const TensorD a = random_tensor(sa, rng), b = away_from_zero(sb, rng, 0.5, 1.5);
    SCOPED_TRACE(shape_str(sa) + " op " + shape_str(sb));
    EXPECT_TRUE(gradcheck_passes([](const std::vector<VariableD>& v) { return add(v[0], v[1]); }, {a, b}));
    EXPECT_TRUE(gradcheck_passes([](const std::vector<VariableD>& v) { return sub(v[0], v[1]); }, {a, b}));
    EXPECT_TRUE(gradcheck_passes([](const std::vector<VariableD>& v) { return mul(v[0], v[1]); }, {a, b}));
    EXPECT_TRUE(gradcheck_passes([](const std::vector<VariableD>& v) { return div(v[0], v[1]); }, {a, b}));
  }
}

TEST(Elementwise, OnlyTheNeededGradientIsComputed) {
  Rng rng(5);
  VariableD a(random_tensor({3, 4}, rng), true);
  VariableD b(random_tensor({4}, rng), false);
  sum(mul(a, b)).backward();
  EXPECT_TRUE(a.grad().defined());
  EXPECT_FALSE(b.grad().defined());
  for (int64_t i = 0; i < 12; ++i) EXPECT_DOUBLE_EQ(a.grad()[i], b.value()[i % 4]);
}

TEST(Elementwise, UnaryGradients) {
  Rng rng(6);
  const TensorD x = random_tensor({3, 5, 2}, rng, -2, 2);
  const TensorD pos = random_tensor({4, 3}, rng, 0.3, 2.0);
  const TensorD off_kink = away_from_zero({5, 3}, rng, 0.1, 1.0);
  using Fn = std::function<VariableD(const std::vector<VariableD>&)>;
  const std::vector<std::pair<std::string, std::pair<Fn, TensorD>>> cases = {
      {"add_scalar", {[](const std::vector<VariableD>& v) { return add_scalar(v[0], 1.5); }, x}},
      {"mul_scalar", {[](const std::vector<VariableD>& v) { return mul_scalar(v[0], -0.7); }, x}},
      {"neg", {[](const std::vector<VariableD>& v) { return neg(v[0]); }, x}},
      {"exp", {[](const std::vector<VariableD>& v) { return exp(v[0]); }, x}},
      {"log", {[](const std::vector<VariableD>& v) { return log(v[0]); }, pos}},
      {"sqrt", {[](const std::vector<VariableD>& v) { return sqrt(v[0]); }, pos}},
      {"relu", {[](const std::vector<VariableD>& v) { return relu(v[0]); }, off_kink}},
      {"sigmoid", {[](const std::vector<VariableD>& v) { return sigmoid(v[0]); }, x}},
  };
  for (const auto& [name, c] : cases) EXPECT_TRUE(gradcheck_passes(c.first, {c.second})) << name;
}

TEST(Elementwise, BackwardAddsIntoExistingGradients) {
  VariableD x(TensorD({2, 3}, 2.0), true);
  sum(mul_scalar(x, 3.0)).backward();
  sum(exp(x)).backward();
  EXPECT_DOUBLE_EQ(x.grad()[4], 3.0 + std::exp(2.0));
}

TEST(Elementwise, ShapeErrorsNameTheOp) {
  VariableD a(TensorD({2, 3})), b(TensorD({4}));
  EXPECT_TRUE(throws_shape_error([&] { add(a, b); }, "add"));
  EXPECT_TRUE(throws_shape_error([&] { sub(a, b); }, "sub"));
  EXPECT_TRUE(throws_shape_error([&] { mul(a, b); }, "mul"));
  EXPECT_TRUE(throws_shape_error([&] { div(a, b); }, "div"));
  // A default-constructed Variable is an error naming the op and the input, not a crash.
  EXPECT_TRUE(throws_shape_error([&] { add(a, VariableD()); }, "add"));
  EXPECT_TRUE(throws_shape_error([&] { relu(VariableD()); }, "relu"));
  EXPECT_TRUE(throws_shape_error([&] { sum(VariableD()); }, "sum"));
  EXPECT_TRUE(throws_shape_error([&] { concat<double>({a, VariableD()}, 0); }, "concat"));
  EXPECT_TRUE(throws_shape_error([&] { softmax_cross_entropy(VariableD(), {}); }, "softmax_cross_entropy"));
}

TEST(Elementwise, FloatMatchesDouble) {
  Rng rng(7);
  const TensorD a = random_tensor({2, 3, 4, 5}, rng), b = random_tensor({1, 3, 1, 1}, rng);
  const Tensor af = a.cast<float>(), bf = b.cast<float>();
  const Tensor out = sigmoid(add(mul(Variable(af), Variable(bf)), Variable(bf))).value();
  const TensorD ref = sigmoid(add(mul(VariableD(a), VariableD(b)), VariableD(b))).value();
  EXPECT_LT(max_abs_diff(out.cast<double>(), ref), 1e-6);
}

}  // namespace
}  // namespace affctx
