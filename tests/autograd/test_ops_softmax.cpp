// softmax / log_softmax along any axis, and inverted dropout.
#include <cmath>

#include "op_test_util.h"

namespace affctx {
namespace {

using testing::gradcheck_passes;
using testing::max_abs_diff;
using testing::random_tensor;
using testing::throws_shape_error;
using V = std::vector<VariableD>;

TEST(Softmax, HandComputedValues) {
  VariableD x(TensorD::from_data({1, 3}, std::vector<double>{1, 2, 3}.data(), 3));
  const TensorD p = softmax(x, 1).value();
  EXPECT_NEAR(p[0], 0.0900305732, 1e-9);
  EXPECT_NEAR(p[1], 0.2447284711, 1e-9);
  EXPECT_NEAR(p[2], 0.6652409558, 1e-9);
  const TensorD lp = log_softmax(x, -1).value();
  EXPECT_NEAR(lp[2], -0.4076059644, 1e-9);
  EXPECT_NEAR(lp[0], -2.4076059644, 1e-9);
}

TEST(Softmax, SumsToOneAlongAMiddleAxisAndMatchesLogSoftmax) {
  Rng rng(1);
  VariableD x(random_tensor({2, 5, 3, 4}, rng, -3, 3));
  const TensorD p = softmax(x, 1).value();
  const TensorD lp = log_softmax(x, 1).value();
  for (int n = 0; n < 2; ++n)
    for (int s = 0; s < 12; ++s) {
      double total = 0;
      for (int c = 0; c < 5; ++c) total += p[(n * 5 + c) * 12 + s];
      EXPECT_NEAR(total, 1.0, 1e-12);
    }
  for (int64_t i = 0; i < p.numel(); ++i) EXPECT_NEAR(std::log(p[i]), lp[i], 1e-12);
}

TEST(Softmax, HugeLogitsDoNotOverflow) {
  Variable x(Tensor::from_data({2, 2}, std::vector<float>{1000, 1001, -1000, -1001}.data(), 4));
  const Tensor p = softmax(x, 1).value();
  EXPECT_NEAR(p[1], 0.7310586f, 1e-6);
  EXPECT_NEAR(p[2], 0.7310586f, 1e-6);
  const Tensor lp = log_softmax(x, 1).value();
  EXPECT_NEAR(lp[0], -1.3132616f, 1e-5);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(std::isfinite(lp[i]));
}

TEST(Softmax, GradientsOnEveryAxis) {
  Rng rng(2);
  const TensorD x = random_tensor({3, 4, 5}, rng, -2, 2);
  for (int axis : {0, 1, 2, -1}) {
    EXPECT_TRUE(gradcheck_passes([axis](const V& v) { return softmax(v[0], axis); }, {x})) << axis;
    EXPECT_TRUE(gradcheck_passes([axis](const V& v) { return log_softmax(v[0], axis); }, {x})) << axis;
  }
  // Wider than one lane block along the inner axis: the blocked loop splits lanes.
  const TensorD wide = random_tensor({2, 3, 300}, rng);
  VariableD w(wide);
  const TensorD p = softmax(w, 1).value();
  EXPECT_NEAR(p[0 * 300 + 299] + p[1 * 300 + 299] + p[2 * 300 + 299], 1.0, 1e-12);
}

TEST(Softmax, BadAxisNamesTheOp) {
  VariableD x(TensorD({2, 3}));
  EXPECT_TRUE(throws_shape_error([&] { softmax(x, 2); }, "softmax"));
  EXPECT_TRUE(throws_shape_error([&] { log_softmax(x, -3); }, "log_softmax"));
}

TEST(Dropout, IdentityOutsideTrainingAndAtZero) {
  Rng rng(3);
  VariableD x(random_tensor({4, 5}, rng), true);
  const uint64_t before = Rng(rng).next();
  EXPECT_EQ(dropout(x, 0.5, /*training=*/false, rng).impl(), x.impl());
  EXPECT_EQ(dropout(x, 0.0, /*training=*/true, rng).impl(), x.impl());
  EXPECT_EQ(Rng(rng).next(), before);  // nothing was drawn
}

TEST(Dropout, DropsAboutPAndScalesTheRest) {
  Rng rng(4);
  Variable x(Tensor({200, 500}, 2.0f));
  const Tensor y = dropout(x, 0.3, true, rng).value();
  int64_t zeros = 0;
  for (int64_t i = 0; i < y.numel(); ++i) {
    if (y[i] == 0.f) {
      ++zeros;
    } else {
      EXPECT_FLOAT_EQ(y[i], 2.0f / 0.7f);
    }
  }
  EXPECT_NEAR(static_cast<double>(zeros) / y.numel(), 0.3, 0.01);
}

TEST(Dropout, SameSeedSameMaskAndGradientIsTheMask) {
  Rng rng(5);
  const TensorD x = random_tensor({3, 7}, rng);
  Rng r1(99), r2(99);
  EXPECT_EQ(max_abs_diff(dropout(VariableD(x), 0.4, true, r1).value(), dropout(VariableD(x), 0.4, true, r2).value()),
            0.0);
  EXPECT_TRUE(gradcheck_passes([](const V& v) {
    Rng r(7);  // the same mask at every evaluation
    return dropout(v[0], 0.4, true, r);
  }, {x}));
}

TEST(Dropout, ProbabilityOutOfRangeIsRejected) {
  Rng rng(6);
  VariableD x(TensorD({2}));
  for (double p : {1.0, -0.1, std::nan("")}) {
    try {
      dropout(x, p, true, rng);
      ADD_FAILURE() << "p = " << p << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("dropout"), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace affctx
