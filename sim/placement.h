// Where things rest on the table top: each object's footprint is the rectangle of its tool-frame bounding box
// in the table plane, turned by its yaw. Two objects whose footprints (grown by a margin) do not overlap cannot
// touch, whatever their shapes, since each lies inside the prism over its footprint.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "core/random.h"
#include "sim/shape.h"

namespace affctx::sim {

struct Footprint {
  Vec2 centre = Vec2::Zero();  // table plane, world
  double yaw = 0;              // radians, about z
  Vec2 half = Vec2::Zero();    // half extents along the object's own x and y

  std::array<Vec2, 4> corners() const;
};

// Whether a and b, each grown by `margin` on every side, overlap (separating axes of two rectangles).
bool footprints_overlap(const Footprint& a, const Footprint& b, double margin);

// Whether f lies within |x| <= table_half.x() - margin, |y| <= table_half.y() - margin.
bool footprint_on_table(const Footprint& f, const Vec2& table_half, double margin);

// A request: the object's half extents and, optionally, its fixed (x, y, yaw).
struct PlacementRequest {
  Vec2 half = Vec2::Zero();
  std::optional<Vec3> fixed;
};

// Footprints for every request, in order: the fixed ones where asked, the others at uniformly random positions
// and yaws on the table, tried largest first, each up to `attempts` times, none overlapping another or leaving
// the table; a layout where one cannot be placed starts over, up to `restarts` times. Returns nothing when some
// request cannot be placed; `failed` (optional) gets its index (for a fixed request: it overlaps an earlier one
// or leaves the table).
std::optional<std::vector<Footprint>> place_footprints(const std::vector<PlacementRequest>& requests,
                                                       const Vec2& table_half, double margin, Rng& rng,
                                                       int attempts = 300, int restarts = 20, int* failed = nullptr);

}  // namespace affctx::sim
