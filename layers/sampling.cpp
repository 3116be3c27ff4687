#include "layers/sampling.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace affctx {

std::vector<int> sample_without_replacement(const std::vector<int>& pool, int count, Rng& rng) {
  std::vector<int> items = pool;
  const size_t take = count < 0 ? 0 : std::min(items.size(), static_cast<size_t>(count));
  for (size_t i = 0; i < take; ++i) {
    const size_t j =
        static_cast<size_t>(rng.uniform_int(static_cast<int64_t>(i), static_cast<int64_t>(items.size() - 1)));
    std::swap(items[i], items[j]);
  }
  items.resize(take);
  return items;
}

std::vector<int> sample_with_replacement(const std::vector<int>& pool, int count, Rng& rng) {
  if (count <= 0) return {};
  if (pool.empty()) throw std::invalid_argument("sample_with_replacement: empty pool");
  std::vector<int> items(count);
  for (int& item : items) item = pool[static_cast<size_t>(rng.uniform_int(0, static_cast<int64_t>(pool.size() - 1)))];
  return items;
}

}  // namespace affctx
