#include "sim/props.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/colour.h"
#include "sim/model_kit.h"

namespace affctx::sim {

namespace {

using namespace kit;

ToolPart prop_part(std::string name, Shape shape, Pose pose, Material m) {
  return part(std::move(name), std::move(shape), pose, 0, {}, m);
}

Material matte(Rng& rng, const Vec3& colour, double density) {
  Material m;
  m.albedo = vary_colour(rng, colour, 0.15);
  m.specular = u(rng, 0.02, 0.1);
  m.shininess = 10;
  m.texture = Texture::kNoise;
  m.texture_strength = u(rng, 0.03, 0.1);
  m.texture_scale = 0.004;
  m.density = density;
  return m;
}

// A polygon containing the circle of radius r (its edges touch it), counter-clockwise.
std::vector<Vec2> circle_polygon(double r, int n) {
  std::vector<Vec2> v;
  const double outer = r / std::cos(kPi / n);
  for (int k = 0; k < n; ++k) v.emplace_back(outer * std::cos(2 * kPi * k / n), outer * std::sin(2 * kPi * k / n));
  return v;
}

void build_peg(PropModel& p, Rng& rng) {
  const Material block = wood(rng);
  const double side = u(rng, 0.07, 0.09), height = u(rng, 0.04, 0.05), floor = 0.008;
  const double hole = u(rng, 0.011, 0.014), peg_r = hole - u(rng, 0.001, 0.002);
  const double depth = height - floor, peg_length = 2 * depth;  // half of the peg in the slot
  p.model.parts.push_back(prop_part("block_floor", box(Vec3(side / 2, side / 2, floor / 2), 0.001),
                                    at(Vec3(0, 0, floor / 2)), block));
  p.model.parts.push_back(prop_part("block", prism(rect_outline(-side / 2, side / 2, side / 2), depth, 0,
                                                   {circle_polygon(hole, 32)}),
                                    at(Vec3(0, 0, floor + depth / 2)), block));
  p.model.parts.push_back(prop_part("peg", cylinder(peg_r, peg_length / 2, 0.001), at(Vec3(0, 0, floor + peg_length / 2)),
                                    rng.bernoulli(0.5) ? plastic(rng) : wood(rng)));
  p.target = Vec3(0, 0, floor + peg_length);
  p.task_affordance = kPound;
}

void build_string(PropModel& p, Rng& rng) {
  const Material post = rng.bernoulli(0.5) ? wood(rng) : plastic(rng);
  const double span = u(rng, 0.14, 0.22), post_h = u(rng, 0.08, 0.12), post_r = u(rng, 0.006, 0.009);
  const double foot = 0.006, string_r = u(rng, 0.0012, 0.002), string_z = foot + post_h * u(rng, 0.8, 0.9);
  for (int side : {-1, 1}) {
    const double x = side * span / 2;
    p.model.parts.push_back(prop_part("foot", box(Vec3(0.025, 0.025, foot / 2), 0.001), at(Vec3(x, 0, foot / 2)), post));
    p.model.parts.push_back(prop_part("post", cylinder(post_r, post_h / 2, 0.001), at(Vec3(x, 0, foot + post_h / 2)),
                                      post));
  }
  // The string ends inside the posts, where it is tied.
  p.model.parts.push_back(prop_part("string", capsule(Vec3(-span / 2, 0, string_z), Vec3(span / 2, 0, string_z), string_r),
                                    Pose::Identity(),
                                    matte(rng, rng.bernoulli(0.5) ? srgb(230, 225, 210) : srgb(200, 40, 40), 1300)));
  p.target = Vec3(0, 0, string_z);
  p.task_affordance = kCut;
}

// A heap of beans as a sandpile: beans dropped around the centre onto a grid of columns a bean wide, each rolling
// on to the lowest of the eight neighbouring columns while it stands more than one bean higher (an angle of
// repose of about 35 degrees), so the heap is a rough cone. A column's beans sit one on another, nested to 0.7 of
// a bean's height, jittered and turned at random.
void build_beans(PropModel& p, Rng& rng) {
  const double r = u(rng, 0.0035, 0.0045), spread = u(rng, 0.008, 0.012);
  const int count = static_cast<int>(rng.uniform_int(60, 100));
  const Vec3 colour = rng.bernoulli(0.5) ? srgb(120, 40, 30) : srgb(215, 195, 150);  // kidney or white beans
  constexpr int kGrid = 21, kMid = kGrid / 2;
  const double cell = 2 * r, layer = 1.4 * r;
  std::vector<int> height(kGrid * kGrid, 0);
  const auto at_cell = [&](int i, int j) -> int& { return height[i * kGrid + j]; };
  for (int k = 0; k < count; ++k) {
    int i = std::clamp(kMid + static_cast<int>(std::lround(rng.normal(0, spread) / cell)), 1, kGrid - 2);
    int j = std::clamp(kMid + static_cast<int>(std::lround(rng.normal(0, spread) / cell)), 1, kGrid - 2);
    for (;;) {
      int best_i = i, best_j = j;
      for (const auto& [di, dj] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {1, -1}, {-1, 1}, {-1, -1}}) {
        const int ni = std::clamp(i + di, 0, kGrid - 1), nj = std::clamp(j + dj, 0, kGrid - 1);
        if (at_cell(ni, nj) < at_cell(best_i, best_j)) {
          best_i = ni;
          best_j = nj;
        }
      }
      if (at_cell(i, j) - at_cell(best_i, best_j) <= 1) break;
      i = best_i;
      j = best_j;
    }
    ++at_cell(i, j);
  }
  Vec2 centre = Vec2::Zero();
  int tallest = 0;
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j) {
      centre += at_cell(i, j) * Vec2(i - kMid, j - kMid) * cell;
      tallest = std::max(tallest, at_cell(i, j));
    }
  centre /= static_cast<double>(count);
  // The top: the tallest column nearest the heap's centre; the target is on the surface above its top bean.
  Vec2 top_xy = Vec2::Zero();
  double top_distance = 1e9;
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j)
      for (int level = 0; level < at_cell(i, j); ++level) {
        const Vec3 c((i - kMid) * cell + u(rng, -0.2, 0.2) * r, (j - kMid) * cell + u(rng, -0.2, 0.2) * r,
                     r + level * layer);
        const double yaw = u(rng, 0, kPi), half = r * u(rng, 0.2, 0.45);
        const Vec3 axis(std::cos(yaw) * half, std::sin(yaw) * half, 0);
        p.model.parts.push_back(prop_part("bean", capsule(c - axis, c + axis, r), Pose::Identity(), matte(rng, colour, 1200)));
        const double d = (c.head<2>() - centre).norm();
        if (level == tallest - 1 && d < top_distance) {
          top_distance = d;
          top_xy = c.head<2>();
        }
      }
  Vec3 q(top_xy.x(), top_xy.y(), r + tallest * layer + 0.01);
  for (int step = 0; step < 200; ++step) {
    const double d = tool_sdf(p.model, q);
    if (d < 1e-7) break;
    q.z() -= d;
  }
  p.target = q;
  p.task_affordance = kScoop;
}

}  // namespace

const std::vector<std::string>& prop_kinds() {
  static const std::vector<std::string> kinds = {"peg", "string", "beans"};
  return kinds;
}

PropModel build_prop(const std::string& kind, Rng& rng) {
  PropModel p;
  p.kind = kind;
  p.model.category = kind;
  if (kind == "peg") {
    build_peg(p, rng);
  } else if (kind == "string") {
    build_string(p, rng);
  } else if (kind == "beans") {
    build_beans(p, rng);
  } else {
    throw std::invalid_argument("build_prop: unknown prop '" + kind + "' (one of peg, string, beans)");
  }
  compute_mass_properties(p.model);
  // The tool frame's conventions: the lowest point at z = 0, the footprint's bounding box centred.
  ToolModel& m = p.model;
  for (int k = 0; k < 3; ++k) {
    m.aabb_max[k] = tool_support(m, Vec3::Unit(k));
    m.aabb_min[k] = -tool_support(m, -Vec3::Unit(k));
  }
  const Vec3 shift(-(m.aabb_min.x() + m.aabb_max.x()) / 2, -(m.aabb_min.y() + m.aabb_max.y()) / 2, -m.aabb_min.z());
  for (ToolPart& part : m.parts) part.pose.translation() += shift;
  m.center_of_mass += shift;
  m.aabb_min += shift;
  m.aabb_max += shift;
  p.target += shift;
  return p;
}

}  // namespace affctx::sim
