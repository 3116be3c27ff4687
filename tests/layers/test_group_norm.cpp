// GroupNorm: gradient check in double, and the normalised statistics of each group.
#include <gtest/gtest.h>

#include "autograd/gradcheck.h"
#include "autograd/init.h"
#include "layers/group_norm.h"

namespace affctx {
namespace {

TEST(GroupNorm, Gradcheck) {
  Rng rng(9);
  TensorD x({2, 6, 3, 5}), gamma({6}), beta({6});
  init::uniform(x, rng, -2.0, 2.0);
  init::uniform(gamma, rng, 0.5, 1.5);
  init::uniform(beta, rng, -1.0, 1.0);
  const GradcheckResult r = gradcheck(
      [](const std::vector<VariableD>& v) { return group_norm<double>(v[0], 3, v[1], v[2]); }, {x, gamma, beta});
  EXPECT_TRUE(r.ok) << r.report;
  EXPECT_EQ(r.checked, 2 * 6 * 15 + 12);
}

TEST(GroupNorm, GroupsHaveZeroMeanUnitVariance) {
  Rng rng(10);
  TensorD x({1, 4, 4, 4});
  init::uniform(x, rng, 3.0, 9.0);
  const VariableD one(TensorD({4}, 1.0)), zero(TensorD({4}, 0.0));
  const TensorD y = group_norm<double>(VariableD(x), 2, one, zero, 0.0).value();
  for (int g = 0; g < 2; ++g) {
    double sum = 0, sq = 0;
    for (int i = 0; i < 32; ++i) {
      sum += y[g * 32 + i];
      sq += y[g * 32 + i] * y[g * 32 + i];
    }
    EXPECT_NEAR(sum / 32, 0.0, 1e-12);
    EXPECT_NEAR(sq / 32, 1.0, 1e-9);
  }
  EXPECT_THROW(group_norm<double>(VariableD(x), 3, one, zero), ShapeError);
}

TEST(GroupNorm, ModuleShrinksGroupsToADivisor) {
  EXPECT_EQ(GroupNorm(12, 8).groups(), 6);
  EXPECT_EQ(GroupNorm(4, 8).groups(), 4);
}

}  // namespace
}  // namespace affctx
