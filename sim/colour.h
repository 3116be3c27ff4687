// Colours of the synthetic world: albedos are linear RGB in [0, 1]; palettes are written in 8-bit sRGB.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/random.h"
#include "sim/shape.h"

namespace affctx::sim {

// 8-bit sRGB (gamma 2.2) -> linear albedo.
inline Vec3 srgb(double r, double g, double b) {
  const auto linear = [](double c) { return std::pow(c / 255.0, 2.2); };
  return {linear(r), linear(g), linear(b)};
}

// Each channel scaled by a factor drawn from [1 - amount, 1 + amount], kept a valid albedo.
inline Vec3 vary_colour(Rng& rng, const Vec3& colour, double amount) {
  Vec3 out;
  for (int k = 0; k < 3; ++k) out[k] = std::clamp(colour[k] * (1 + rng.uniform(-amount, amount)), 0.003, 0.95);
  return out;
}

}  // namespace affctx::sim
