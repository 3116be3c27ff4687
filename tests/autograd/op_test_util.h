// Helpers shared by the op tests: random inputs, gradient checks with a readable failure, shape-error checks.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "autograd/gradcheck.h"
#include "autograd/ops.h"

namespace affctx::testing {

// Uniform in [lo, hi].
inline TensorD random_tensor(const Shape& shape, Rng& rng, double lo = -1.0, double hi = 1.0) {
  TensorD t(shape);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = rng.uniform(lo, hi);
  return t;
}

// Uniform in [lo, hi] with a random sign: keeps inputs away from 0 (relu, |x| kinks, division).
inline TensorD away_from_zero(const Shape& shape, Rng& rng, double lo = 0.2, double hi = 1.0) {
  TensorD t(shape);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = (rng.bernoulli(0.5) ? 1 : -1) * rng.uniform(lo, hi);
  return t;
}

inline ::testing::AssertionResult gradcheck_passes(const GradcheckFn& f, const std::vector<TensorD>& inputs,
                                                   const GradcheckOptions& options = GradcheckOptions()) {
  const GradcheckResult r = gradcheck(f, inputs, options);
  if (r.checked == 0) return ::testing::AssertionFailure() << "gradcheck checked no element";
  if (r.ok) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max abs error " << r.max_abs_error << "\n" << r.report;
}

// Runs `f`, expecting a ShapeError whose message starts with "<op>:".
template <typename F>
::testing::AssertionResult throws_shape_error(F f, const std::string& op) {
  try {
    f();
  } catch (const ShapeError& e) {
    const std::string what = e.what();
    if (what.rfind(op + ":", 0) == 0) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "message does not start with '" << op << ":': " << what;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw a non-ShapeError: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

inline double max_abs_diff(const TensorD& a, const TensorD& b) {
  EXPECT_EQ(a.shape(), b.shape());
  double m = 0;
  for (int64_t i = 0; i < a.numel(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

}  // namespace affctx::testing
