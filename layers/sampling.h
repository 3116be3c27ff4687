// Random subsets for target sampling (RPN anchors, RoIs), drawn from the caller's Rng so runs are reproducible.
#pragma once

#include <vector>

#include "core/random.h"

namespace affctx {

// `count` distinct elements of `pool` in random order (partial Fisher-Yates); all of them, shuffled, when
// count >= pool.size(). np.random.choice(pool, count, replace=False).
std::vector<int> sample_without_replacement(const std::vector<int>& pool, int count, Rng& rng);

// `count` elements of `pool` drawn uniformly with replacement; pool must be non-empty when count > 0.
std::vector<int> sample_with_replacement(const std::vector<int>& pool, int count, Rng& rng);

}  // namespace affctx
