// Losses: forward values against hand-computed numbers, gradients in double, ignore rules, bad input.
#include <cmath>

#include "op_test_util.h"

namespace affctx {
namespace {

using testing::gradcheck_passes;
using testing::random_tensor;
using testing::throws_shape_error;
using V = std::vector<VariableD>;

TensorD values(const Shape& shape, std::vector<double> v) { return TensorD::from_data(shape, v.data(), v.size()); }

// ---- softmax_cross_entropy ----

TEST(SoftmaxCrossEntropy, HandComputedValues) {
  VariableD logits(values({2, 3}, {1, 2, 3, 0, 0, 0}));
  // Row 0, label 2: log(1 + e^-1 + e^-2) = 0.40760596; row 1, label 0: log 3 = 1.09861229.
  EXPECT_NEAR(softmax_cross_entropy(logits, {2, 0}).item(), (0.4076059644 + 1.0986122887) / 2, 1e-9);
  EXPECT_NEAR(softmax_cross_entropy(logits, {2, -1}).item(), 0.4076059644, 1e-9);
  EXPECT_NEAR(softmax_cross_entropy(logits, {255, 0}, 255).item(), 1.0986122887, 1e-9);
  // [N, C, H, W]: the class axis is strided. Pixel 0 logits (0, 0), label 1: log 2; pixel 1 logits (1, 0),
  // label 0: log(1 + e^-1).
  VariableD map(values({1, 2, 1, 2}, {0, 1, 0, 0}));
  EXPECT_NEAR(softmax_cross_entropy(map, {1, 0}).item(), (0.6931471806 + 0.3132616875) / 2, 1e-9);
}

TEST(SoftmaxCrossEntropy, Gradients) {
  Rng rng(1);
  const std::vector<int> labels = {3, -1, 0, 2, 1};
  EXPECT_TRUE(gradcheck_passes([&](const V& v) { return softmax_cross_entropy(v[0], labels); },
                               {random_tensor({5, 4}, rng, -2, 2)}));
  std::vector<int> pixel_labels(2 * 3 * 4);
  for (size_t k = 0; k < pixel_labels.size(); ++k) pixel_labels[k] = k % 5 == 0 ? 255 : static_cast<int>(k % 3);
  EXPECT_TRUE(gradcheck_passes([&](const V& v) { return softmax_cross_entropy(v[0], pixel_labels, 255); },
                               {random_tensor({2, 3, 3, 4}, rng, -2, 2)}));
}

TEST(SoftmaxCrossEntropy, AllIgnoredGivesZeroAndZeroGradient) {
  VariableD logits(values({2, 3}, {1, 2, 3, 4, 5, 6}), true);
  VariableD loss = softmax_cross_entropy(logits, {-1, -1});
  EXPECT_EQ(loss.item(), 0.0);
  loss.backward();
  ASSERT_TRUE(logits.grad().defined());
  for (int64_t i = 0; i < 6; ++i) EXPECT_EQ(logits.grad()[i], 0.0);
}

TEST(SoftmaxCrossEntropy, BadInputNamesTheOp) {
  VariableD logits(TensorD({2, 3}));
  EXPECT_TRUE(throws_shape_error([&] { softmax_cross_entropy(logits, {0}); }, "softmax_cross_entropy"));
  EXPECT_TRUE(throws_shape_error([&] { softmax_cross_entropy(VariableD(TensorD({3})), {0, 1, 2}); },
                                 "softmax_cross_entropy"));
  try {
    softmax_cross_entropy(logits, {0, 3});
    FAIL() << "label 3 of 3 classes accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("softmax_cross_entropy:", 0), 0u) << what;
    EXPECT_NE(what.find("position 1"), std::string::npos) << what;
  }
}

// ---- soft_cross_entropy, kl_div ----

TEST(SoftCrossEntropy, HandComputedValuesAndIgnoredPixel) {
  // lse(1,2,3) = 3.40760596; CE = lse - t.x = 3.40760596 - 2.3.
  VariableD logits(values({1, 3}, {1, 2, 3}));
  EXPECT_NEAR(soft_cross_entropy(logits, values({1, 3}, {0.2, 0.3, 0.5})).item(), 1.1076059644, 1e-9);
  // The second row's target is all zero: it is ignored, not counted in the mean.
  VariableD two(values({2, 3}, {1, 2, 3, 5, -1, 0}));
  EXPECT_NEAR(soft_cross_entropy(two, values({2, 3}, {0.2, 0.3, 0.5, 0, 0, 0})).item(), 1.1076059644, 1e-9);
  EXPECT_EQ(soft_cross_entropy(two, TensorD({2, 3})).item(), 0.0);
}

TEST(KlDiv, HandComputedValuesWithZeroTargets) {
  VariableD logits(values({1, 3}, {1, 2, 3}));
  // sum t log t = 0.2 ln 0.2 + 0.3 ln 0.3 + 0.5 ln 0.5 = -1.02965301.
  EXPECT_NEAR(kl_div(logits, values({1, 3}, {0.2, 0.3, 0.5})).item(), 1.1076059644 - 1.0296530140, 1e-9);
  // 0 log 0 = 0: CE = 3.40760596 - 2.5, sum t log t = ln 0.5.
  EXPECT_NEAR(kl_div(logits, values({1, 3}, {0, 0.5, 0.5})).item(), 0.9076059644 - 0.6931471806, 1e-9);
  // KL of a distribution to itself is 0.
  const TensorD p = softmax(logits, 1).value();
  EXPECT_NEAR(kl_div(logits, p).item(), 0.0, 1e-12);
}

TEST(SoftCrossEntropy, GradientsWithAnIgnoredPixelAndZeros) {
  Rng rng(2);
  // [N, C, H, W] targets: a random distribution per pixel, some classes exactly 0, pixel (1, :, 2, 3) all 0.
  const Shape shape = {2, 3, 3, 4};
  TensorD target(shape);
  for (int n = 0; n < 2; ++n)
    for (int s = 0; s < 12; ++s) {
      double total = 0;
      for (int c = 0; c < 3; ++c) {
        const double t = (s + c) % 4 == 0 ? 0.0 : rng.uniform(0.1, 1.0);
        target[(n * 3 + c) * 12 + s] = t;
        total += t;
      }
      for (int c = 0; c < 3; ++c) target[(n * 3 + c) * 12 + s] /= total;
    }
  for (int c = 0; c < 3; ++c) target[(1 * 3 + c) * 12 + 2 * 4 + 3] = 0.0;
  const TensorD logits = random_tensor(shape, rng, -2, 2);
  EXPECT_TRUE(gradcheck_passes([&](const V& v) { return soft_cross_entropy(v[0], target, 1); }, {logits}));
  EXPECT_TRUE(gradcheck_passes([&](const V& v) { return kl_div(v[0], target, 1); }, {logits}));
  // Along the last axis of a matrix.
  TensorD t2 = values({2, 3}, {0.1, 0.6, 0.3, 0, 1, 0});
  EXPECT_TRUE(gradcheck_passes([&](const V& v) { return soft_cross_entropy(v[0], t2, -1); },
                               {random_tensor({2, 3}, rng)}));
  EXPECT_TRUE(gradcheck_passes([&](const V& v) { return kl_div(v[0], t2, -1); }, {random_tensor({2, 3}, rng)}));
}

TEST(SoftCrossEntropy, BadInputNamesTheOp) {
  VariableD logits(TensorD({2, 3}));
  EXPECT_TRUE(throws_shape_error([&] { soft_cross_entropy(logits, TensorD({3, 2})); }, "soft_cross_entropy"));
  EXPECT_TRUE(throws_shape_error([&] { kl_div(logits, TensorD({2, 3}), 2); }, "kl_div"));
  EXPECT_THROW(kl_div(logits, values({2, 3}, {0.5, 0.5, 0, std::nan(""), 0, 1})), std::invalid_argument);
  EXPECT_THROW(soft_cross_entropy(logits, values({2, 3}, {1.5, -0.5, 0, 0, 0, 1})), std::invalid_argument);
}

// ---- bce_with_logits ----

TEST(BceWithLogits, HandComputedValues) {
  VariableD x(values({3}, {2, -1, 0}));
  const TensorD t = values({3}, {1, 0, 0.5});
  // log(1 + e^-2) = 0.12692801, log(1 + e^-1) = 0.31326169, log 2 = 0.69314718.
  EXPECT_NEAR(bce_with_logits(x, t).item(), (0.1269280110 + 0.3132616875 + 0.6931471806) / 3, 1e-9);
  EXPECT_NEAR(bce_with_logits(x, t, values({3}, {1, 2, 3}), 2.0).item(),
              (0.1269280110 + 2 * 0.3132616875 + 3 * 0.6931471806) / 2, 1e-9);
  // Huge logits stay finite, in float too.
  Variable big(Tensor::from_data({2}, std::vector<float>{1000, -1000}.data(), 2));
  EXPECT_FLOAT_EQ(bce_with_logits(big, Tensor::from_data({2}, std::vector<float>{0, 1}.data(), 2)).item(), 1000.f);
}

TEST(BceWithLogits, GradientsWithWeights) {
  Rng rng(3);
  const TensorD t = random_tensor({3, 4, 5}, rng, 0, 1);
  const TensorD w = random_tensor({3, 4, 5}, rng, 0, 2);
  const TensorD x = random_tensor({3, 4, 5}, rng, -3, 3);
  EXPECT_TRUE(gradcheck_passes([&](const V& v) { return bce_with_logits(v[0], t); }, {x}));
  EXPECT_TRUE(gradcheck_passes([&](const V& v) { return bce_with_logits(v[0], t, w, 7.0); }, {x}));
  EXPECT_TRUE(throws_shape_error([&] { bce_with_logits(VariableD(x), TensorD({3, 4})); }, "bce_with_logits"));
  EXPECT_TRUE(throws_shape_error([&] { bce_with_logits(VariableD(x), t, TensorD({5})); }, "bce_with_logits"));
}

// ---- smooth_l1 ----

TEST(SmoothL1, HandComputedValuesOnBothSidesOfTheKink) {
  // sigma 3: the kink is at |d| = 1/9. d = 0.05 -> 0.5*9*0.0025; 0.5 -> 0.5 - 0.5/9; -0.3 -> 0.3 - 0.5/9.
  VariableD pred(values({3}, {0.05, 0.5, -0.3}));
  const TensorD target(Shape{3});
  EXPECT_NEAR(smooth_l1(pred, target, 3.0).item(), 0.01125 + 0.4444444444 + 0.2444444444, 1e-9);
  // inside_w moves d across the kink: d = (0.1, 0.5, -0.03) -> 0.045, 0.44444444, 0.00405.
  const TensorD in = values({3}, {2, 1, 0.1}), out = values({3}, {1, 0.5, 2});
  EXPECT_NEAR(smooth_l1(pred, target, 3.0, in).item(), 0.045 + 0.4444444444 + 0.00405, 1e-9);
  EXPECT_NEAR(smooth_l1(pred, target, 3.0, in, out, 4.0).item(), (0.045 + 0.2222222222 + 0.0081) / 4, 1e-9);
  // sigma 1 is the classic smooth-L1: 0.5 d^2 below 1, |d| - 0.5 above.
  VariableD p1(values({2}, {0.5, 3}));
  EXPECT_NEAR(smooth_l1(p1, TensorD(Shape{2}), 1.0).item(), 0.125 + 2.5, 1e-12);
}

TEST(SmoothL1, GradientsAwayFromTheKink) {
  Rng rng(4);
  const Shape shape = {4, 5};
  const double sigma = 3.0, kink = 1.0 / 9.0;
  TensorD target = random_tensor(shape, rng), inside(shape), outside = random_tensor(shape, rng, 0.5, 2), pred(shape);
  for (int64_t i = 0; i < pred.numel(); ++i) {
    // Half the elements inside the quadratic zone, half on the linear side, none within 0.02 of the kink.
    const double mag = i % 2 ? rng.uniform(0.005, kink - 0.02) : rng.uniform(kink + 0.02, 1.0);
    const double d = rng.bernoulli(0.5) ? mag : -mag;
    inside[i] = rng.uniform(0.5, 2.0);
    pred[i] = target[i] + d / inside[i];
  }
  EXPECT_TRUE(gradcheck_passes([&](const V& v) { return smooth_l1(v[0], target, sigma, inside, outside, 3.0); },
                               {pred}));
  EXPECT_TRUE(gradcheck_passes([&](const V& v) { return smooth_l1(v[0], target, sigma, inside); }, {pred}));
}

TEST(SmoothL1, BadInputNamesTheOp) {
  VariableD pred(TensorD({2, 4}));
  EXPECT_TRUE(throws_shape_error([&] { smooth_l1(pred, TensorD({4, 2}), 1.0); }, "smooth_l1"));
  EXPECT_TRUE(throws_shape_error([&] { smooth_l1(pred, TensorD({2, 4}), 1.0, TensorD({4})); }, "smooth_l1"));
  EXPECT_TRUE(
      throws_shape_error([&] { smooth_l1(pred, TensorD({2, 4}), 1.0, TensorD(), TensorD({2, 3})); }, "smooth_l1"));
  EXPECT_THROW(smooth_l1(pred, TensorD({2, 4}), 0.0), std::invalid_argument);
}

TEST(Losses, FloatMatchesDouble) {
  Rng rng(5);
  const TensorD x = random_tensor({4, 3}, rng, -2, 2), t = random_tensor({4, 3}, rng, 0, 1);
  const Tensor xf = x.cast<float>(), tf = t.cast<float>();
  EXPECT_NEAR(softmax_cross_entropy(Variable(xf), {0, 1, -1, 2}).item(),
              softmax_cross_entropy(VariableD(x), {0, 1, -1, 2}).item(), 1e-6);
  EXPECT_NEAR(bce_with_logits(Variable(xf), tf).item(), bce_with_logits(VariableD(x), t).item(), 1e-6);
  EXPECT_NEAR(smooth_l1(Variable(xf), tf, 3.0).item(), smooth_l1(VariableD(x), t, 3.0).item(), 1e-5);
}

}  // namespace
}  // namespace affctx
