#include "core/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace affctx {

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  q = std::clamp(q, 0.0, 1.0);
  const double at = q * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(at));
  const size_t hi = std::min(values.size() - 1, lo + 1);
  // Only the two order statistics around `at` are needed: nth_element twice instead of a sort.
  std::nth_element(values.begin(), values.begin() + static_cast<long>(lo), values.end());
  const double low = values[lo];
  if (hi == lo) return low;
  const double high = *std::min_element(values.begin() + static_cast<long>(lo) + 1, values.end());
  return low + (at - static_cast<double>(lo)) * (high - low);
}

double median(std::vector<double> values) { return quantile(std::move(values), 0.5); }

}  // namespace affctx
