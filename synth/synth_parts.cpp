#include "synth/synth_parts.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "datasets/umd_format.h"

namespace affctx::datasets {

namespace {

constexpr float kPi = 3.14159265358979f;

// Ranks of a part: its own affordance first, then plausible secondary uses (a mug wall can be grasped, a
// turner plate can scoop), as label_rank.mat records them.
std::array<uint8_t, 7> ranks_of(int primary, std::initializer_list<std::pair<int, int>> secondary) {
  std::array<uint8_t, 7> ranks{};
  ranks[primary - 1] = 1;
  for (const auto& [affordance, rank] : secondary) ranks[affordance - 1] = static_cast<uint8_t>(rank);
  return ranks;
}

cv::Vec3f jitter(Rng& rng, cv::Vec3f colour, float amount) {
  for (int k = 0; k < 3; ++k)
    colour[k] = std::clamp(colour[k] + static_cast<float>(rng.uniform(-amount, amount)), 10.f, 245.f);
  return colour;
}

// Handles come in the colours of real tool handles; which one is drawn per tool.
cv::Vec3f handle_colour(Rng& rng) {
  static const cv::Vec3f palette[] = {{30, 30, 35},   {40, 40, 190}, {170, 80, 30},  {60, 110, 160},
                                      {40, 170, 200}, {60, 140, 60}, {120, 120, 125}, {50, 70, 120}};
  return jitter(rng, palette[rng.next() % 8], 20);
}
cv::Vec3f metal_colour(Rng& rng) { return jitter(rng, {185, 180, 175}, 20); }
cv::Vec3f ceramic_colour(Rng& rng) {
  static const cv::Vec3f palette[] = {{230, 230, 230}, {60, 60, 200},  {200, 120, 40}, {80, 170, 80},
                                      {200, 200, 90},  {140, 60, 140}, {40, 40, 40},   {120, 180, 230}};
  return jitter(rng, palette[rng.next() % 8], 20);
}

float u(Rng& rng, float lo, float hi) { return static_cast<float>(rng.uniform(lo, hi)); }

Part handle(Rng& rng, float length, float width, cv::Vec3f colour) {
  Part p;
  p.shape = PartShape::kCapsule;
  p.affordance = kGrasp;
  p.ranks = ranks_of(kGrasp, {{kWrapGrasp, 2}});
  p.length = length;
  p.width = width;
  p.height = width * u(rng, 0.7f, 0.9f);  // a handle is about as tall as it is wide
  p.albedo = colour;
  p.texture = u(rng, 0.05f, 0.2f);
  // Handle along -x, ending at the origin where the working part begins.
  p.cx = -length / 2;
  return p;
}

Part blade(Rng& rng, float length, float width, float taper) {
  Part p;
  p.shape = PartShape::kBlade;
  p.affordance = kCut;
  p.ranks = ranks_of(kCut, {{kSupport, 2}});
  p.length = length;
  p.width = width;
  p.taper = taper;
  p.height = u(rng, 2.5f, 4.f);
  p.albedo = metal_colour(rng);
  p.texture = 0.03f;
  p.shininess = 0.8f;
  p.cx = length / 2;
  return p;
}

Part dish(Rng& rng, float length, float width, float depth, cv::Vec3f colour) {
  Part p;
  p.shape = PartShape::kDish;
  p.affordance = kScoop;
  p.ranks = ranks_of(kScoop, {{kContain, 2}});
  p.length = length;
  p.width = width;
  p.height = u(rng, 14.f, 20.f);
  p.depth = depth;
  p.albedo = colour;
  p.texture = 0.05f;
  p.shininess = 0.5f;
  p.cx = length / 2 - 2;
  return p;
}

Part block(Rng& rng, float length, float width, float height, cv::Vec3f colour) {
  Part p;
  p.shape = PartShape::kBlock;
  p.affordance = kPound;
  p.ranks = ranks_of(kPound, {{kSupport, 2}});
  p.length = length;
  p.width = width;
  p.height = height;
  p.albedo = colour;
  p.texture = u(rng, 0.05f, 0.15f);
  p.shininess = 0.3f;
  return p;
}

Part plate(Rng& rng, float length, float width, cv::Vec3f colour) {
  Part p;
  p.shape = PartShape::kPlate;
  p.affordance = kSupport;
  p.ranks = ranks_of(kSupport, {{kScoop, 2}});
  p.length = length;
  p.width = width;
  p.height = u(rng, 4.f, 7.f);
  p.albedo = colour;
  p.texture = 0.05f;
  p.shininess = 0.5f;
  p.cx = length / 2 - 2;
  return p;
}

Part ring(int affordance, std::array<uint8_t, 7> ranks, float r_inner, float r_outer, float height,
          cv::Vec3f colour) {
  Part p;
  p.shape = PartShape::kRing;
  p.affordance = affordance;
  p.ranks = ranks;
  p.r_inner = r_inner;
  p.r_outer = r_outer;
  p.height = height;
  p.albedo = colour;
  p.texture = 0.05f;
  p.shininess = 0.4f;
  return p;
}

Part cavity(float radius, float height, float depth, cv::Vec3f colour) {
  Part p;
  p.shape = PartShape::kCavity;
  p.affordance = kContain;
  p.ranks = ranks_of(kContain, {{kScoop, 2}});
  p.r_outer = radius;
  p.height = height;
  p.depth = depth;
  p.albedo = colour * 0.8f;  // the inside is in its own shadow
  p.texture = 0.03f;
  return p;
}

// A round container: optional handle loop, then the outer wall (wrap-grasp) or a thin rim (contain), then the
// cavity inside it.
void add_container(Tool& tool, Rng& rng, float radius, float wall, float height, bool wall_is_wrap_grasp,
                   bool loop_handle) {
  const cv::Vec3f colour = ceramic_colour(rng);
  if (loop_handle) {
    Part loop = ring(kGrasp, ranks_of(kGrasp, {{kWrapGrasp, 3}}), u(rng, 14, 20), u(rng, 30, 36),
                     height * u(rng, 0.5f, 0.7f), colour);
    loop.cx = radius + wall + loop.r_inner * 0.6f;
    tool.parts.push_back(loop);
  }
  if (wall_is_wrap_grasp) {
    tool.parts.push_back(ring(kWrapGrasp, ranks_of(kWrapGrasp, {{kGrasp, 2}}), radius, radius + wall, height, colour));
  } else {
    tool.parts.push_back(ring(kContain, ranks_of(kContain, {{kWrapGrasp, 2}}), radius, radius + wall, height, colour));
  }
  tool.parts.push_back(cavity(radius, height, height * u(rng, 0.7f, 0.85f), colour));
}

// Knife and saw: a handle and a blade (a saw's wide, with teeth).
void add_bladed(std::vector<Part>& parts, const std::string& category, Rng& rng, const cv::Vec3f& grip) {
  if (category == "knife") {
    parts.push_back(handle(rng, u(rng, 110, 150), u(rng, 24, 32), grip));
    parts.push_back(blade(rng, u(rng, 170, 220), u(rng, 30, 42), u(rng, 0.7f, 0.9f)));
  } else {
    parts.push_back(handle(rng, u(rng, 100, 130), u(rng, 34, 44), grip));
    Part b = blade(rng, u(rng, 220, 270), u(rng, 55, 75), u(rng, 0.2f, 0.4f));
    b.teeth = u(rng, 5, 8);
    b.tooth_pitch = u(rng, 9, 13);
    parts.push_back(b);
  }
}

// Scissors (finger loops) and shears (two handles): two grips, then two blades, opened by `spread`.
void add_scissors(std::vector<Part>& parts, bool shears, Rng& rng, const cv::Vec3f& grip) {
  const float spread = u(rng, 0.06f, 0.12f);
  for (int side : {-1, 1}) {
    if (shears) {
      Part h = handle(rng, u(rng, 110, 140), u(rng, 22, 28), grip);
      h.cx = -h.length / 2 * std::cos(spread);
      h.cy = side * h.length / 2 * std::sin(spread) * 2.5f;
      h.angle = -side * spread * 2.5f;
      parts.push_back(h);
    } else {
      Part loop = ring(kGrasp, ranks_of(kGrasp, {{kWrapGrasp, 3}}), u(rng, 13, 18), u(rng, 26, 32),
                       u(rng, 9, 13), grip);
      loop.cx = -loop.r_outer - 6;
      loop.cy = side * (loop.r_outer + 2);
      parts.push_back(loop);
    }
  }
  const float length = shears ? u(rng, 200, 240) : u(rng, 130, 170);
  const float width = shears ? u(rng, 22, 28) : u(rng, 18, 24);
  for (int side : {-1, 1}) {
    Part b = blade(rng, length, width, u(rng, 0.6f, 0.8f));
    b.angle = side * spread;
    b.cx = length / 2 * std::cos(spread);
    b.cy = side * length / 2 * std::sin(spread);
    parts.push_back(b);
  }
}

// Hammer, mallet and tenderizer: a long handle and a pounding head across its end.
void add_pounding(std::vector<Part>& parts, const std::string& category, Rng& rng, const cv::Vec3f& grip) {
  const float handle_length = u(rng, 190, 250);
  parts.push_back(handle(rng, handle_length, u(rng, 24, 32), grip));
  Part head;
  if (category == "hammer") {
    head = block(rng, u(rng, 32, 42), u(rng, 100, 130), u(rng, 32, 40), metal_colour(rng) * 0.6f);
  } else if (category == "mallet") {
    head = block(rng, u(rng, 60, 75), u(rng, 110, 140), u(rng, 50, 62), jitter(rng, {60, 110, 170}, 30));
  } else {
    head = block(rng, u(rng, 60, 75), u(rng, 60, 75), u(rng, 40, 50), metal_colour(rng) * 0.8f);
    head.bumps = u(rng, 4, 7);
  }
  head.cx = head.length / 2 - 4;
  parts.push_back(head);
}

// Spoon, scoop and trowel: a handle and a dish.
void add_scooping(std::vector<Part>& parts, const std::string& category, Rng& rng, const cv::Vec3f& grip) {
  const cv::Vec3f colour = rng.bernoulli(0.5) ? metal_colour(rng) : grip;
  if (category == "spoon") {
    parts.push_back(handle(rng, u(rng, 150, 190), u(rng, 16, 22), colour));
    parts.push_back(dish(rng, u(rng, 70, 90), u(rng, 45, 55), u(rng, 6, 10), colour));
  } else if (category == "scoop") {
    parts.push_back(handle(rng, u(rng, 110, 140), u(rng, 26, 34), grip));
    parts.push_back(dish(rng, u(rng, 110, 130), u(rng, 75, 90), u(rng, 10, 14), metal_colour(rng)));
  } else {
    parts.push_back(handle(rng, u(rng, 110, 140), u(rng, 26, 34), grip));
    parts.push_back(dish(rng, u(rng, 140, 170), u(rng, 70, 85), u(rng, 6, 9), metal_colour(rng)));
  }
}

// Shovel and turner: a handle and a flat plate (a turner's sometimes slotted).
void add_plated(std::vector<Part>& parts, const std::string& category, Rng& rng, const cv::Vec3f& grip) {
  if (category == "shovel") {
    parts.push_back(handle(rng, u(rng, 180, 220), u(rng, 26, 34), grip));
    parts.push_back(plate(rng, u(rng, 120, 150), u(rng, 95, 115), metal_colour(rng) * 0.85f));
  } else {
    parts.push_back(handle(rng, u(rng, 150, 190), u(rng, 20, 28), grip));
    Part p = plate(rng, u(rng, 90, 115), u(rng, 70, 90), rng.bernoulli(0.5) ? metal_colour(rng) : grip);
    p.slots = static_cast<float>(rng.uniform_int(0, 3));
    parts.push_back(p);
  }
}

// A ladle: a long handle, and a metal rim around the cavity at its end.
void add_ladle(std::vector<Part>& parts, Rng& rng, const cv::Vec3f& grip) {
  parts.push_back(handle(rng, u(rng, 190, 230), u(rng, 18, 24), grip));
  const float radius = u(rng, 45, 58);
  Part rim = ring(kContain, ranks_of(kContain, {{kWrapGrasp, 2}}), radius, radius + 6, u(rng, 40, 55),
                  metal_colour(rng));
  Part inside = cavity(radius, rim.height, rim.height * u(rng, 0.7f, 0.85f), rim.albedo);
  rim.cx = inside.cx = radius + 4;
  parts.push_back(rim);
  parts.push_back(inside);
}

// Centre the object on its bounding box so it turns about its middle on the rotating table; then its radius.
void centre_parts(Tool& tool) {
  auto& parts = tool.parts;
  float x_min = 1e9f, x_max = -1e9f;
  for (const Part& p : parts) {
    const float extent = p.shape == PartShape::kRing || p.shape == PartShape::kCavity ? p.r_outer : p.length / 2;
    x_min = std::min(x_min, p.cx - extent);
    x_max = std::max(x_max, p.cx + extent);
  }
  const float shift = (x_min + x_max) / 2;
  for (Part& p : parts) p.cx -= shift;
  for (const Part& p : parts) tool.radius = std::max(tool.radius, std::hypot(p.cx, p.cy) + part_extent(p));
}

}  // namespace

Tool build_tool(const std::string& category, Rng& rng) {
  Tool tool;
  tool.category = category;
  auto& parts = tool.parts;
  const cv::Vec3f grip = handle_colour(rng);
  if (category == "knife" || category == "saw") {
    add_bladed(parts, category, rng, grip);
  } else if (category == "scissors" || category == "shears") {
    add_scissors(parts, category == "shears", rng, grip);
  } else if (category == "hammer" || category == "mallet" || category == "tenderizer") {
    add_pounding(parts, category, rng, grip);
  } else if (category == "spoon" || category == "scoop" || category == "trowel") {
    add_scooping(parts, category, rng, grip);
  } else if (category == "shovel" || category == "turner") {
    add_plated(parts, category, rng, grip);
  } else if (category == "ladle") {
    add_ladle(parts, rng, grip);
  } else if (category == "bowl") {
    add_container(tool, rng, u(rng, 85, 110), u(rng, 6, 9), u(rng, 50, 70), false, false);
  } else if (category == "cup") {
    add_container(tool, rng, u(rng, 55, 70), u(rng, 16, 22), u(rng, 85, 110), true, false);
  } else if (category == "mug") {
    add_container(tool, rng, u(rng, 55, 70), u(rng, 16, 22), u(rng, 85, 110), true, true);
  } else if (category == "pot") {
    add_container(tool, rng, u(rng, 80, 105), u(rng, 16, 22), u(rng, 100, 130), true, false);
  } else {
    throw std::invalid_argument("build_tool: unknown category '" + category + "'");
  }
  centre_parts(tool);
  return tool;
}

float part_extent(const Part& p) {
  if (p.shape == PartShape::kRing || p.shape == PartShape::kCavity) return p.r_outer;
  return 0.5f * std::hypot(p.length + p.width, p.width + 2 * p.teeth);
}

bool part_height(const Part& p, float x, float y, float* height_mm) {
  const float dx = x - p.cx, dy = y - p.cy;
  const float c = std::cos(p.angle), s = std::sin(p.angle);
  return part_height_local(p, c * dx + s * dy, -s * dx + c * dy, height_mm);
}

bool part_height_local(const Part& p, float a, float b, float* height_mm) {
  switch (p.shape) {
    case PartShape::kCapsule: {
      const float half = p.length / 2, radius = p.width / 2;
      const float along = std::clamp(a, -half, half);
      const float t2 = ((a - along) * (a - along) + b * b) / (radius * radius);
      if (t2 > 1.f) return false;
      *height_mm = 3.f + (p.height - 3.f) * std::sqrt(1.f - t2);  // round cross-section
      return true;
    }
    case PartShape::kBlade: {
      const float q = (a + p.length / 2) / p.length;  // 0 at the handle, 1 at the tip
      if (q < 0.f || q > 1.f) return false;
      const float spine = p.width / 2;
      float edge = -p.width / 2 + p.width * p.taper * q * q;  // the edge curves up to the tip
      if (p.teeth > 0) {
        const float phase = std::fmod(a + 1000.f * p.tooth_pitch, p.tooth_pitch) / p.tooth_pitch;
        edge += p.teeth * std::abs(2.f * phase - 1.f);
      }
      if (b < edge || b > spine) return false;
      const float across = (b - edge) / std::max(1.f, spine - edge);  // 0 at the edge, 1 at the spine
      *height_mm = 1.f + (p.height - 1.f) * std::min(1.f, 3.f * across);  // bevel to a thin edge
      return true;
    }
    case PartShape::kDish: {
      const float r2 = (2 * a / p.length) * (2 * a / p.length) + (2 * b / p.width) * (2 * b / p.width);
      if (r2 > 1.f) return false;
      *height_mm = p.height - p.depth * (1.f - r2);  // concave: lowest in the middle
      return true;
    }
    case PartShape::kCavity: {
      const float r2 = (a * a + b * b) / (p.r_outer * p.r_outer);
      if (r2 > 1.f) return false;
      const float floor = p.height - p.depth;
      *height_mm = floor + (p.height - floor) * r2 * r2 * r2;  // flat floor, steep inner wall
      return true;
    }
    case PartShape::kRing: {
      const float r = std::hypot(a, b);
      if (r < p.r_inner || r > p.r_outer) return false;
      const float t = (r - p.r_inner) / (p.r_outer - p.r_inner);
      *height_mm = p.height * (0.8f + 0.2f * std::sin(kPi * t));
      return true;
    }
    case PartShape::kBlock: {
      const float ea = p.length / 2 - std::abs(a), eb = p.width / 2 - std::abs(b);
      if (ea < 0 || eb < 0) return false;
      const float bevel = std::min(1.f, std::min(ea, eb) / 6.f);
      float h = p.height * (0.75f + 0.25f * bevel);
      if (p.bumps > 0) h += p.bumps * std::abs(std::sin(a * 0.45f) * std::sin(b * 0.45f));
      *height_mm = h;
      return true;
    }
    case PartShape::kPlate: {
      const float half_l = p.length / 2, half_w = p.width / 2, corner = std::min(half_l, half_w) * 0.35f;
      const float qa = std::abs(a) - (half_l - corner), qb = std::abs(b) - (half_w - corner);
      if (std::abs(a) > half_l || std::abs(b) > half_w) return false;
      if (qa > 0 && qb > 0 && qa * qa + qb * qb > corner * corner) return false;
      if (p.slots > 0 && std::abs(a) < half_l * 0.6f) {
        const float pitch = p.width / (p.slots + 1);
        for (int k = 1; k <= static_cast<int>(p.slots); ++k) {
          if (std::abs(b + half_w - k * pitch) < 3.f) return false;
        }
      }
      *height_mm = p.height;
      return true;
    }
  }
  return false;
}

}  // namespace affctx::datasets
