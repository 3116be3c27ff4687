// Seeds of the synthetic generators: one 64-bit seed per (dataset seed, name, number), so that every tool and
// every frame draws from its own stream and the bytes written do not depend on the thread count or order.
#pragma once

#include <cstdint>
#include <string>

namespace affctx::datasets {

inline uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

inline uint64_t mix_seed(uint64_t seed, const std::string& text, uint64_t extra) {
  uint64_t h = splitmix64(seed);
  for (unsigned char c : text) h = splitmix64(h ^ c);
  return splitmix64(h ^ extra);
}

}  // namespace affctx::datasets
