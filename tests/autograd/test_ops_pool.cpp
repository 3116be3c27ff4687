// max_pool2d: output sizes (PyTorch's floor/ceil rules), values against direct loops, gradients.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "autograd/gradcheck.h"
#include "autograd/ops.h"
#include "tests/autograd/conv_test_util.h"

namespace affctx {
namespace {

// Distinct values at least 0.01 apart (a shuffled ramp), so no window has a tie and finite differences with
// eps 1e-6 never move the argmax.
TensorD tie_free(const Shape& shape, Rng& rng) {
  TensorD t(shape);
  std::vector<double> values(t.numel());
  for (size_t i = 0; i < values.size(); ++i) values[i] = 0.01 * double(i) - 0.005 * double(values.size());
  std::shuffle(values.begin(), values.end(), rng.engine());
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = values[i];
  return t;
}

TensorD direct_max_pool(const TensorD& x, const Pool2dOptions& o, int64_t oh, int64_t ow) {
  const int64_t planes = x.size(0) * x.size(1), h = x.size(2), w = x.size(3);
  TensorD out({x.size(0), x.size(1), oh, ow});
  for (int64_t c = 0; c < planes; ++c)
    for (int64_t oy = 0; oy < oh; ++oy)
      for (int64_t ox = 0; ox < ow; ++ox) {
        double best = -std::numeric_limits<double>::infinity();
        for (int64_t ky = 0; ky < o.kernel_y; ++ky)
          for (int64_t kx = 0; kx < o.kernel_x; ++kx) {
            const int64_t y = oy * o.stride_y - o.pad_y + ky, xx = ox * o.stride_x - o.pad_x + kx;
            if (y >= 0 && y < h && xx >= 0 && xx < w) best = std::max(best, x[(c * h + y) * w + xx]);
          }
        out[(c * oh + oy) * ow + ox] = best;
      }
  return out;
}

// Sizes as PyTorch 1.13's max_pool2d gives them (floor, ceil) for a square input of `size`.
struct SizeCase {
  int size, kernel, stride, pad;
  int64_t floor_out, ceil_out;
};

TEST(MaxPool2d, OutputSizesFollowPyTorch) {
  const SizeCase cases[] = {{7, 2, 2, 0, 3, 4}, {6, 3, 2, 1, 3, 4}, {9, 3, 2, 1, 5, 5},
                            {8, 3, 3, 1, 3, 3}, {5, 2, 2, 1, 3, 3}, {13, 3, 2, 0, 6, 6}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.size);
    Variable x(Tensor({1, 1, c.size, c.size}));
    EXPECT_EQ(max_pool2d(x, Pool2dOptions::square(c.kernel, c.stride, c.pad, false)).size(3), c.floor_out);
    EXPECT_EQ(max_pool2d(x, Pool2dOptions::square(c.kernel, c.stride, c.pad, true)).size(3), c.ceil_out);
  }
}

const std::vector<Pool2dOptions>& pool_cases() {
  static const std::vector<Pool2dOptions> cases = {
      Pool2dOptions::square(2, 2),                 // VGG
      Pool2dOptions::square(2, 2, 0, true),        // ceil mode on odd sizes
      Pool2dOptions::square(3, 2, 1, true),        // padding + ceil
      {3, 2, 1, 2, 1, 0, false},                   // non-square kernel and stride, padding in y only
      Pool2dOptions::square(3, 1, 1),              // overlapping windows, stride 1
  };
  return cases;
}

TEST(MaxPool2d, ForwardMatchesDirectLoops) {
  Rng rng(2);
  for (const auto& o : pool_cases()) {
    const TensorD x = reference::random_tensor<double>({2, 3, 7, 9}, rng);
    VariableD y = max_pool2d(VariableD(x), o);
    EXPECT_EQ(reference::max_abs_diff(y.value(), direct_max_pool(x, o, y.size(2), y.size(3))), 0.0);
  }
}

TEST(MaxPool2d, GradcheckEveryGeometry) {
  for (const auto& o : pool_cases()) {
    Rng rng(9);
    auto result = gradcheck([o](const std::vector<VariableD>& in) { return max_pool2d(in[0], o); },
                            {tie_free({2, 3, 7, 9}, rng)});
    EXPECT_TRUE(result.ok) << result.report;
  }
}

TEST(MaxPool2d, TiedWindowSendsTheGradientToItsFirstMaximum) {
  VariableD x(TensorD({1, 1, 2, 4}, 1.0), true);
  VariableD y = max_pool2d(x, Pool2dOptions::square(2, 2));
  y.backward(TensorD({1, 1, 1, 2}, 1.0));
  const double expected[] = {1, 0, 1, 0, 0, 0, 0, 0};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(x.grad()[i], expected[i]) << i;
}

TEST(MaxPool2d, BadOptionsAreShapeErrors) {
  Variable x(Tensor({1, 1, 4, 4}));
  EXPECT_THROW(max_pool2d(x, Pool2dOptions::square(2, 2, 2)), ShapeError);  // pad > kernel / 2
  EXPECT_THROW(max_pool2d(x, Pool2dOptions::square(5, 1)), ShapeError);     // window larger than the input
  EXPECT_THROW(max_pool2d(Variable(Tensor({4, 4})), Pool2dOptions()), ShapeError);
}

}  // namespace
}  // namespace affctx
