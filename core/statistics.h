// Small statistics over samples, with one rule everywhere: the q-quantile interpolates linearly between the order
// statistics at (n - 1) q (Hyndman and Fan's type 7, the default of numpy and R), so the median is the middle value
// or the mean of the two middle values. Used by the arm's geometry (heights of a region), calibration residuals,
// target errors and the benchmarks' timings.
#pragma once

#include <vector>

namespace affctx {

// The q-quantile (q in [0, 1], clamped) of `values`, which it reorders. NaN for no values.
double quantile(std::vector<double> values, double q);
double median(std::vector<double> values);

}  // namespace affctx
