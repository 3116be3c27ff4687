#include "sim/textures.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace affctx::sim {

namespace {

uint32_t hash3(int x, int y, int z, uint32_t seed) {
  uint32_t h = seed ^ 0x9E3779B9u;
  h ^= static_cast<uint32_t>(x) * 0x85EBCA6Bu;
  h = (h << 13) | (h >> 19);
  h ^= static_cast<uint32_t>(y) * 0xC2B2AE35u;
  h = (h << 13) | (h >> 19);
  h ^= static_cast<uint32_t>(z) * 0x27D4EB2Fu;
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  return h;
}
double lattice(int x, int y, int z, uint32_t seed) { return hash3(x, y, z, seed) * (2.0 / 4294967295.0) - 1.0; }

// Smooth value noise in [-1, 1] with unit feature size.
double value_noise(const Vec3& p, uint32_t seed = 7) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const int x = static_cast<int>(fx), y = static_cast<int>(fy), z = static_cast<int>(fz);
  const auto smooth = [](double t) { return t * t * (3 - 2 * t); };
  const double tx = smooth(p.x() - fx), ty = smooth(p.y() - fy), tz = smooth(p.z() - fz);
  const auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  const double c00 = lerp(lattice(x, y, z, seed), lattice(x + 1, y, z, seed), tx);
  const double c10 = lerp(lattice(x, y + 1, z, seed), lattice(x + 1, y + 1, z, seed), tx);
  const double c01 = lerp(lattice(x, y, z + 1, seed), lattice(x + 1, y, z + 1, seed), tx);
  const double c11 = lerp(lattice(x, y + 1, z + 1, seed), lattice(x + 1, y + 1, z + 1, seed), tx);
  return lerp(lerp(c00, c10, ty), lerp(c01, c11, ty), tz);
}
double fbm(const Vec3& p) { return (value_noise(p) + 0.5 * value_noise(p * 2.03 + Vec3(5.1, 1.7, 3.3))) / 1.5; }

}  // namespace

Vec3 textured_albedo(const Material& m, const Vec3& p) {
  switch (m.texture) {
    case Texture::kPlain:
      return m.albedo;
    case Texture::kNoise:
      return m.albedo * std::max(0.0, 1 + m.texture_strength * fbm(p / m.texture_scale));
    case Texture::kWoodGrain: {
      const double v = p.y() + 0.6 * p.z() + 0.25 * m.texture_scale * fbm(p / (m.texture_scale * 4));
      const double grain = std::sin(2 * M_PI * v / m.texture_scale);
      return m.albedo * std::max(0.0, 1 + m.texture_strength * (0.6 * grain + 0.4 * fbm(p / (m.texture_scale * 0.5))));
    }
    case Texture::kBrushed:
      return m.albedo * std::max(0.0, 1 + m.texture_strength * value_noise(Vec3(p.x() * 40, p.y() * 3000, p.z() * 3000)));
    case Texture::kStripes:
      return std::sin(2 * M_PI * p.z() / m.texture_scale) > 0.5 ? m.texture_colour : m.albedo;
  }
  return m.albedo;
}

bool marker_albedo(const Solid& s, const Vec3& p, Vec3* albedo) {
  const double hx = s.half_extents.x(), hy = s.half_extents.y();
  const double side = std::min(0.05, 0.3 * std::min(hx, hy)), inset = 0.008;
  const double ax = std::abs(p.x()), ay = std::abs(p.y());
  const double x0 = hx - inset - side, y0 = hy - inset - side;
  if (ax < x0 || ax > hx - inset || ay < y0 || ay > hy - inset) return false;
  const int corner = (p.x() > 0 ? 1 : 0) + (p.y() > 0 ? 2 : 0);
  const int i = std::clamp(static_cast<int>((ax - x0) / side * 8), 0, 7);
  const int j = std::clamp(static_cast<int>((ay - y0) / side * 8), 0, 7);
  bool white;
  if (i == 0 || j == 0 || i == 7 || j == 7) {
    white = true;
  } else if (i == 1 || j == 1 || i == 6 || j == 6) {
    white = false;
  } else {
    white = hash3(i, j, corner, static_cast<uint32_t>(s.marker_seed)) & 1u;
  }
  *albedo = white ? Vec3(0.75, 0.75, 0.72) : Vec3(0.02, 0.02, 0.02);
  return true;
}

}  // namespace affctx::sim
