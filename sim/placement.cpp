#include "sim/placement.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/rotation.h"

namespace affctx::sim {

namespace {


Vec2 axis_of(double yaw, int k) { return k == 0 ? Vec2(std::cos(yaw), std::sin(yaw)) : Vec2(-std::sin(yaw), std::cos(yaw)); }

// Half the width of f's projection onto the unit axis `n`.
double projected_half(const Footprint& f, const Vec2& n, double margin) {
  return (f.half.x() + margin) * std::abs(axis_of(f.yaw, 0).dot(n)) + (f.half.y() + margin) * std::abs(axis_of(f.yaw, 1).dot(n));
}

}  // namespace

std::array<Vec2, 4> Footprint::corners() const {
  const Vec2 ex = axis_of(yaw, 0) * half.x(), ey = axis_of(yaw, 1) * half.y();
  return {centre - ex - ey, centre + ex - ey, centre + ex + ey, centre - ex + ey};
}

bool footprints_overlap(const Footprint& a, const Footprint& b, double margin) {
  const Vec2 d = b.centre - a.centre;
  for (const Footprint* f : {&a, &b}) {
    for (int k = 0; k < 2; ++k) {
      const Vec2 n = axis_of(f->yaw, k);
      // Each grown by margin / 2: together the gap is at least `margin`.
      if (std::abs(d.dot(n)) > projected_half(a, n, margin / 2) + projected_half(b, n, margin / 2)) return false;
    }
  }
  return true;
}

bool footprint_on_table(const Footprint& f, const Vec2& table_half, double margin) {
  for (int k = 0; k < 2; ++k) {
    const double reach = projected_half(f, Vec2::Unit(k), 0);
    if (std::abs(f.centre[k]) + reach > table_half[k] - margin) return false;
  }
  return true;
}

std::optional<std::vector<Footprint>> place_footprints(const std::vector<PlacementRequest>& requests,
                                                       const Vec2& table_half, double margin, Rng& rng,
                                                       int attempts, int restarts, int* failed) {
  std::vector<Footprint> out(requests.size());
  std::vector<size_t> placed;
  for (size_t i = 0; i < requests.size(); ++i) {
    if (!requests[i].fixed) continue;
    const Vec3& f = *requests[i].fixed;
    out[i] = {Vec2(f.x(), f.y()), f.z(), requests[i].half};
    bool ok = footprint_on_table(out[i], table_half, 0);
    for (size_t j : placed) ok = ok && !footprints_overlap(out[i], out[j], margin);
    if (!ok) {
      if (failed) *failed = static_cast<int>(i);
      return std::nullopt;
    }
    placed.push_back(i);
  }
  // The largest first: small objects fit in the gaps the large ones leave.
  std::vector<size_t> order;
  for (size_t i = 0; i < requests.size(); ++i)
    if (!requests[i].fixed) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return requests[a].half.prod() > requests[b].half.prod();
  });
  // A random layout can box itself in; then it starts over (the fixed ones stay).
  const std::vector<size_t> fixed = placed;
  int stuck = -1;
  for (int restart = 0; restart < restarts; ++restart) {
    placed = fixed;
    stuck = -1;
    for (size_t i : order) {
      bool ok = false;
      for (int attempt = 0; attempt < attempts && !ok; ++attempt) {
        Footprint f{Vec2::Zero(), rng.uniform(-kPi, kPi), requests[i].half};
        // The centre within the table less the footprint's reach at this yaw.
        const Vec2 room(table_half.x() - margin - projected_half(f, Vec2::UnitX(), 0),
                        table_half.y() - margin - projected_half(f, Vec2::UnitY(), 0));
        if (room.x() < 0 || room.y() < 0) continue;
        f.centre = Vec2(rng.uniform(-room.x(), room.x()), rng.uniform(-room.y(), room.y()));
        ok = true;
        for (size_t j : placed) ok = ok && !footprints_overlap(f, out[j], margin);
        if (ok) out[i] = f;
      }
      if (!ok) {
        stuck = static_cast<int>(i);
        break;
      }
      placed.push_back(i);
    }
    if (stuck < 0) break;
  }
  if (stuck >= 0) {
    if (failed) *failed = stuck;
    return std::nullopt;
  }
  return out;
}

}  // namespace affctx::sim
