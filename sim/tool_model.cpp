#include "sim/tool_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/model_kit.h"

namespace affctx::sim {

namespace {

using namespace kit;

// A knife blade along +x from the origin: a straight spine at +y, the edge curving up to the tip.
std::vector<Vec2> knife_outline(double length, double width, double tip_rise) {
  std::vector<Vec2> v = {{0, 0.35 * width}, {0.9 * length, 0.35 * width}};
  const int n = 8;
  for (int k = 0; k <= n; ++k) {  // tip to heel along the edge
    const double t = static_cast<double>(k) / n;
    const double x = length * (1 - t);
    const double y = -0.65 * width + (0.35 * width * tip_rise + 0.65 * width) * std::pow(1 - t, 3);
    v.emplace_back(x, std::min(y, 0.3 * width));
  }
  v.emplace_back(0, -0.65 * width);
  return v;
}

// A saw blade: from the heel (width w0) to the tip (width w1), teeth along the lower edge.
std::vector<Vec2> saw_outline(double length, double w0, double w1, double pitch, double depth) {
  std::vector<Vec2> v = {{0, w0 / 2}, {length, -w0 / 2 + w1}};
  const int teeth = std::max(4, static_cast<int>(length / pitch));
  for (int k = teeth; k >= 0; --k) {
    const double x = length * k / teeth;
    v.emplace_back(x, -w0 / 2);
    if (k > 0) v.emplace_back(x - length / teeth * 0.35, -w0 / 2 + depth);
  }
  return v;
}

void build_knife(ToolModel& t, Rng& rng) {
  const double r = u(rng, 0.008, 0.012);
  t.parts.push_back(round_handle(rng, u(rng, 0.09, 0.13), r, r, handle_material(rng)));
  const double length = u(rng, 0.10, 0.20), width = u(rng, 0.018, 0.040);
  t.parts.push_back(part("blade", prism(knife_outline(length, width, u(rng, 0.0, 0.8)), u(rng, 0.0015, 0.0025)),
                         at(Vec3(0, 0, r)), kCut, kBladeRanks, metal(rng)));
}

void build_saw(ToolModel& t, Rng& rng) {
  const double thickness = u(rng, 0.018, 0.026);
  const Material grip = plastic(rng);
  if (rng.bernoulli(0.5)) {  // a closed pistol grip with a hole for the fingers
    const double l = u(rng, 0.10, 0.13), h = u(rng, 0.08, 0.10);
    const std::vector<Vec2> outer = {{-l, -h * 0.45}, {0.01, -h * 0.45}, {0.01, h * 0.5}, {-l * 0.8, h * 0.55},
                                     {-l, h * 0.3}};
    const std::vector<Vec2> hole = {{-l * 0.75, -h * 0.2}, {-l * 0.25, -h * 0.2}, {-l * 0.25, h * 0.25},
                                    {-l * 0.7, h * 0.3}};
    t.parts.push_back(part("handle", prism(outer, thickness, 0, {hole}), at(Vec3(0, 0, thickness / 2)), kGrasp,
                           kLoopRanks, grip));
  } else {
    const double r = u(rng, 0.012, 0.016);
    t.parts.push_back(round_handle(rng, u(rng, 0.10, 0.13), r, thickness / 2, grip));
  }
  const double length = u(rng, 0.22, 0.34), w0 = u(rng, 0.07, 0.10);
  const double w1 = w0 * u(rng, 0.4, 0.7);
  t.parts.push_back(part("blade", prism(saw_outline(length, w0, w1, u(rng, 0.003, 0.005), u(rng, 0.002, 0.003)),
                                        u(rng, 0.0008, 0.0012)),
                         at(Vec3(0.005, 0, thickness / 2)), kCut, kBladeRanks, metal(rng)));
}

// Scissors (loop handles) and shears (long handles): two blades crossing at a pivot at the origin.
void build_scissors(ToolModel& t, Rng& rng, bool shears) {
  const double spread = u(rng, 0.05, 0.20);
  const double blade_length = shears ? u(rng, 0.08, 0.13) : u(rng, 0.06, 0.10);
  const double blade_width = shears ? u(rng, 0.014, 0.022) : u(rng, 0.010, 0.016);
  const double thickness = u(rng, 0.0015, 0.0025);
  const Material steel = metal(rng), grip = plastic(rng);
  const double lift = shears ? u(rng, 0.010, 0.014) : u(rng, 0.004, 0.006);  // handles are thicker than blades
  for (int side : {-1, 1}) {
    const double angle = side * spread / 2;
    const std::vector<Vec2> blade = {{-0.01, -blade_width / 2}, {blade_length * 0.7, -blade_width * 0.45},
                                     {blade_length, 0}, {blade_length * 0.6, blade_width / 2},
                                     {-0.01, blade_width / 2}};
    t.parts.push_back(part("blade", prism(blade, thickness),
                           at(Vec3(0, 0, lift + side * thickness / 2), rot_z(angle)), kCut, kBladeRanks, steel));
    if (shears) {
      const double r = u(rng, 0.008, 0.012), l = u(rng, 0.10, 0.15);
      const Vec3 dir(-std::cos(angle * 2), std::sin(angle * 2), 0);
      t.parts.push_back(part("handle", capsule(Vec3(-0.01, 0, lift) + dir * 0.01, Vec3(0, 0, lift) + dir * l, r),
                             Pose::Identity(), kGrasp, kHandleRanks, grip));
    } else {
      const double major = u(rng, 0.011, 0.017), minor = u(rng, 0.0025, 0.0035);
      const double reach = u(rng, 0.035, 0.05);
      const Vec3 centre(-reach, side * (major + minor + 0.002), minor);
      t.parts.push_back(part("loop", torus_arc(major, minor, kPi), at(centre), kGrasp, kLoopRanks, grip));
      t.parts.push_back(part("shank", capsule(Vec3(-0.005, 0, minor), centre + Vec3(major * 0.7, -side * major * 0.5, 0),
                                              minor * 1.1),
                             Pose::Identity(), kGrasp, kLoopRanks, grip));
    }
  }
}

// Hammer, mallet and tenderizer: a handle along -x and a head across it (y) at the origin.
void build_pounder(ToolModel& t, Rng& rng, const std::string& category) {
  double head_r, head_half;
  Material head_m;
  Shape head;
  if (category == "hammer") {
    head_r = u(rng, 0.011, 0.016);
    head_half = u(rng, 0.045, 0.065);
    head_m = dark_metal(rng);
    head = cylinder(head_r, head_half, 0.002);
  } else if (category == "mallet") {
    head_r = u(rng, 0.025, 0.045);
    head_half = u(rng, 0.045, 0.07);
    head_m = rng.bernoulli(0.5) ? wood(rng) : plastic(rng);
    if (head_m.density == kPlastic) head_m.density = kRubber * 1.2;
    head = cylinder(head_r, head_half, 0.004);
  } else {  // tenderizer: a square head with textured faces
    head_r = u(rng, 0.02, 0.03);
    head_half = u(rng, 0.03, 0.045);
    head_m = utensil(rng);
    head = box(Vec3(head_r, head_r, head_half), 0.003);
  }
  const double handle_r = category == "mallet" ? u(rng, 0.011, 0.015) : u(rng, 0.010, 0.014);
  const double handle_length = category == "tenderizer" ? u(rng, 0.14, 0.20) : u(rng, 0.20, 0.30);
  t.parts.push_back(round_handle(rng, handle_length, handle_r, head_r, handle_material(rng)));
  t.parts.push_back(part("head", head, at(Vec3(head_r * 0.3, 0, head_r), rot_x(kPi / 2)), kPound, kPoundRanks,
                         head_m));
  if (category == "hammer" && rng.bernoulli(0.6)) {  // a claw behind the head, curving down
    const double claw = u(rng, 0.03, 0.05);
    t.parts.push_back(part("claw", round_cone(Vec3(head_r * 0.3, -head_half * 0.8, head_r),
                                              Vec3(head_r * 0.3, -head_half - claw, head_r * 0.5), head_r * 0.8,
                                              head_r * 0.3),
                           Pose::Identity(), kPound, kPoundRanks, head_m));
  }
}

void build_spoon_like(ToolModel& t, Rng& rng, const std::string& category) {
  const Material m = utensil(rng);
  if (category == "spoon") {
    const double width = u(rng, 0.03, 0.045), depth = u(rng, 0.006, 0.01);
    const double half = width / 2, r = (half * half + depth * depth) / (2 * depth);
    const double elongation = u(rng, 1.3, 1.6), wall = u(rng, 0.0012, 0.002);
    const double rim_z = r * 1 + wall / 2 - (r - depth);  // from the bowl's bottom to its rim
    // The shell keeps the sphere below z = cut: a cap `depth` deep is cut at depth - r.
    t.parts.push_back(part("bowl", shell(r, wall, depth - r, Vec3(elongation, 1, 1)),
                           at(Vec3(half * elongation, 0, r + wall / 2)), kScoop, kScoopRanks, m));
    t.parts.push_back(flat_handle(u(rng, 0.11, 0.15), u(rng, 0.012, 0.022), 0.006, u(rng, 0.002, 0.003), rim_z,
                                  m));
    return;
  }
  const double hr = u(rng, 0.010, 0.015);
  Material grip = handle_material(rng);
  if (category == "scoop") {
    const double r = u(rng, 0.028, 0.04), wall = u(rng, 0.0015, 0.0025);
    const Vec3 scale(u(rng, 1.2, 1.6), 1, u(rng, 0.8, 1.0));
    const double cut = -r * u(rng, 0.0, 0.3);  // a hemisphere or a little shallower
    const double centre = (r + wall / 2) * scale.z(), rim = centre + cut * scale.z();
    t.parts.push_back(part("bowl", shell(r, wall, cut, scale), at(Vec3(r * scale.x(), 0, centre)), kScoop,
                           kScoopRanks, m));
    t.parts.push_back(round_handle(rng, u(rng, 0.10, 0.13), hr, rim * u(rng, 0.8, 1.2), grip));
  } else {  // trowel: a pointed blade curled up at its sides
    const double length = u(rng, 0.12, 0.17), width = u(rng, 0.06, 0.09);
    const double bend = u(rng, 0.04, 0.08);
    t.parts.push_back(part("blade", prism(leaf_outline(length, width, 0.012, u(rng, 0.6, 0.95)), u(rng, 0.0015, 0.002),
                                          bend),
                           at(Vec3(0.01, 0, 0.001)), kScoop, kScoopRanks, metal(rng)));
    t.parts.push_back(round_handle(rng, u(rng, 0.10, 0.13), hr, hr + u(rng, 0.01, 0.025), grip));
    t.parts.push_back(part("neck", capsule(Vec3(-0.005, 0, hr + 0.012), Vec3(0.02, 0, 0.002), 0.004),
                           Pose::Identity(), kScoop, kScoopRanks, metal(rng)));
  }
}

void build_plate_tool(ToolModel& t, Rng& rng, const std::string& category) {
  const Material grip = handle_material(rng);
  if (category == "shovel") {
    const double length = u(rng, 0.12, 0.18), width = u(rng, 0.09, 0.14), hr = u(rng, 0.012, 0.016);
    t.parts.push_back(part("blade", prism(leaf_outline(length, width, 0.02, u(rng, 0.0, 0.6)), u(rng, 0.0015, 0.0025),
                                          u(rng, 0.15, 0.35)),
                           at(Vec3(0.01, 0, 0.001)), kSupport, kSupportRanks, rng.bernoulli(0.7) ? metal(rng) : plastic(rng)));
    const double lift = hr + u(rng, 0.005, 0.02);
    t.parts.push_back(round_handle(rng, u(rng, 0.12, 0.20), hr, lift, grip));
    t.parts.push_back(part("neck", capsule(Vec3(-0.005, 0, lift), Vec3(0.03, 0, 0.002), 0.005), Pose::Identity(),
                           kSupport, kSupportRanks, metal(rng)));
    return;
  }
  // turner: a flat plate with slots on a neck, a flat or round handle
  const double length = u(rng, 0.08, 0.11), width = u(rng, 0.06, 0.09), thickness = u(rng, 0.0015, 0.0025);
  std::vector<std::vector<Vec2>> slots;
  const int n_slots = static_cast<int>(rng.uniform_int(0, 4));
  for (int k = 0; k < n_slots; ++k) {
    const double y = width * 0.6 * ((k + 0.5) / n_slots - 0.5);
    std::vector<Vec2> slot = rect_outline(length * 0.3, length * 0.85, 0.0025);
    for (Vec2& v : slot) v.y() += y;
    slots.push_back(slot);
  }
  std::vector<Vec2> outline = {{0, -0.008}, {length * 0.2, -width / 2}, {length, -width / 2 * 0.95},
                               {length, width / 2 * 0.95}, {length * 0.2, width / 2}, {0, 0.008}};
  const Material plate_m = utensil(rng);
  t.parts.push_back(part("plate", prism(outline, thickness, 0, slots), at(Vec3(0.02, 0, thickness / 2)), kSupport,
                         kSupportRanks, plate_m));
  if (rng.bernoulli(0.5)) {
    t.parts.push_back(flat_handle(u(rng, 0.13, 0.18), u(rng, 0.018, 0.026), 0.008, u(rng, 0.004, 0.008), 0.012,
                                  grip));
  } else {
    const double hr = u(rng, 0.009, 0.013);
    t.parts.push_back(round_handle(rng, u(rng, 0.12, 0.17), hr, hr + 0.008, grip));
  }
  t.parts.push_back(part("neck", capsule(Vec3(-0.01, 0, 0.012), Vec3(0.025, 0, thickness / 2), 0.003),
                         Pose::Identity(), kSupport, kSupportRanks, plate_m));
}

void build_ladle(ToolModel& t, Rng& rng) {
  const Material m = utensil(rng);
  const double r = u(rng, 0.035, 0.05), wall = u(rng, 0.0015, 0.0025);
  const double rim = r + wall / 2;  // a hemisphere: the rim is one radius above the bottom
  t.parts.push_back(part("bowl", shell(r, wall, u(rng, -0.1, 0.1) * r), at(Vec3(0, 0, rim)), kContain, kRimRanks,
                         m));
  const double length = u(rng, 0.20, 0.28), hr = u(rng, 0.004, 0.007);
  const double lift = u(rng, 0.5, 1.0) * rim;
  t.parts.push_back(part("handle", round_cone(Vec3(-r, 0, rim), Vec3(-r - length, 0, rim + lift), hr, hr * 1.3),
                         Pose::Identity(), kGrasp, kHandleRanks, rng.bernoulli(0.5) ? m : handle_material(rng)));
}

void build_container(ToolModel& t, Rng& rng, const std::string& category) {
  const Material m = ceramic(rng);
  if (category == "bowl") {
    if (rng.bernoulli(0.5)) {  // a round shell on a foot ring
      const double r = u(rng, 0.06, 0.09), wall = u(rng, 0.003, 0.006), foot = u(rng, 0.004, 0.008);
      const double cut = -r * u(rng, 0.0, 0.35);
      t.parts.push_back(part("bowl", shell(r, wall, cut), at(Vec3(0, 0, r + wall / 2 + foot * 0.5)), kContain,
                             kRimRanks, m));
      t.parts.push_back(part("foot", cylinder(r * u(rng, 0.35, 0.5), foot / 2, 0.001), at(Vec3(0, 0, foot / 2)),
                             kContain, kRimRanks, m));
    } else {  // a flared frustum
      const double top = u(rng, 0.06, 0.09);
      Shape s = container(top * u(rng, 0.45, 0.65), top, u(rng, 0.045, 0.075), u(rng, 0.003, 0.006),
                          u(rng, 0.004, 0.008));
      t.parts.push_back(part("bowl", s, Pose::Identity(), kContain, kRimRanks, m));
    }
    return;
  }
  double rb, rt, h;
  if (category == "cup") {
    rt = u(rng, 0.032, 0.045);
    rb = rt * u(rng, 0.65, 0.9);
    h = u(rng, 0.08, 0.12);
  } else if (category == "mug") {
    rt = u(rng, 0.036, 0.048);
    rb = rt * u(rng, 0.9, 1.0);
    h = u(rng, 0.085, 0.11);
  } else {  // pot
    rt = u(rng, 0.07, 0.10);
    rb = rt * u(rng, 0.9, 1.0);
    h = u(rng, 0.08, 0.13);
  }
  const bool steel = category == "pot" && rng.bernoulli(0.5);  // steel pots have thin walls
  const double wall_thickness = steel ? u(rng, 0.0012, 0.002) : u(rng, 0.003, 0.006);
  ToolPart wall = part("wall", container(rb, rt, h, wall_thickness, steel ? wall_thickness * 1.5 : u(rng, 0.004, 0.008)),
                       Pose::Identity(), kContain, kContainRanks, steel ? metal(rng) : m);
  wall.outside_affordance = kWrapGrasp;
  wall.outside_ranks = kWallRanks;
  t.parts.push_back(wall);
  if (category == "mug") {
    // A loop handle in the xz-plane on the +x side: torus x -> tool z, torus y -> tool x.
    Eigen::Matrix3d r;
    r.col(0) = Vec3::UnitZ();
    r.col(1) = Vec3::UnitX();
    r.col(2) = Vec3::UnitY();
    const double major = h * u(rng, 0.25, 0.33), minor = u(rng, 0.005, 0.007);
    t.parts.push_back(part("handle", torus_arc(major, minor, kPi * u(rng, 0.5, 0.6)),
                           at(Vec3(rt - major * 0.25, 0, h * u(rng, 0.45, 0.55)), r), kGrasp, kLoopRanks, m));
  }
}

double part_volume_grid(const ToolPart& p, Vec3* centroid) {
  Vec3 lo, hi;
  for (int k = 0; k < 3; ++k) {
    hi[k] = support(p.shape, Vec3::Unit(k));
    lo[k] = -support(p.shape, -Vec3::Unit(k));
  }
  Eigen::Vector3i n;
  for (int k = 0; k < 3; ++k) n[k] = std::clamp(static_cast<int>(std::ceil((hi[k] - lo[k]) / 0.003)), 8, 48);
  const Vec3 step = (hi - lo).cwiseQuotient(n.cast<double>());
  Vec3 sum = Vec3::Zero();
  long inside = 0;
  for (int i = 0; i < n[0]; ++i)
    for (int j = 0; j < n[1]; ++j)
      for (int k = 0; k < n[2]; ++k) {
        const Vec3 q = lo + Vec3((i + 0.5) * step[0], (j + 0.5) * step[1], (k + 0.5) * step[2]);
        if (sdf(p.shape, q) < 0) {
          sum += q;
          ++inside;
        }
      }
  if (inside == 0) {
    *centroid = p.pose * ((lo + hi) / 2);
    return 0;
  }
  *centroid = p.pose * (sum / static_cast<double>(inside));
  return inside * step.prod();
}

void update_bounds(ToolModel& tool) {
  for (int k = 0; k < 3; ++k) {
    tool.aabb_max[k] = tool_support(tool, Vec3::Unit(k));
    tool.aabb_min[k] = -tool_support(tool, -Vec3::Unit(k));
  }
}

}  // namespace

int part_label_at(const ToolPart& part, const Vec3& p_tool, const std::array<uint8_t, 7>** ranks) {
  if (part.outside_affordance != 0 && part.shape.kind == ShapeKind::kContainer &&
      on_container_outside(part.shape, part.pose.inverse() * p_tool)) {
    if (ranks) *ranks = &part.outside_ranks;
    return part.outside_affordance;
  }
  if (ranks) *ranks = &part.ranks;
  return part.affordance;
}

double tool_sdf(const ToolModel& tool, const Vec3& p, int* part) {
  double best = 1e9;
  for (size_t k = 0; k < tool.parts.size(); ++k) {
    const double d = sdf(tool.parts[k].shape, tool.parts[k].pose.inverse() * p);
    if (d < best) {
      best = d;
      if (part) *part = static_cast<int>(k);
    }
  }
  return best;
}

double tool_support(const ToolModel& tool, const Vec3& direction) {
  double best = -1e9;
  for (const ToolPart& p : tool.parts)
    best = std::max(best, support(p.shape, p.pose.linear().transpose() * direction) +
                              p.pose.translation().dot(direction.normalized()));
  return best;
}

void compute_mass_properties(ToolModel& tool) {
  double mass = 0;
  Vec3 moment = Vec3::Zero();
  for (const ToolPart& p : tool.parts) {
    Vec3 centroid;
    const double m = part_volume_grid(p, &centroid) * p.material.density;
    mass += m;
    moment += m * centroid;
  }
  tool.mass = mass;
  tool.center_of_mass = mass > 0 ? Vec3(moment / mass) : Vec3::Zero();
}

Eigen::Matrix3d settle_tool(ToolModel& tool) {
  // The height of the centre of mass above the lowest point when `up` points up.
  const auto height = [&](const Vec3& up) { return tool.center_of_mass.dot(up) + tool_support(tool, -up); };
  Vec3 up = Vec3::UnitZ();
  double h = height(up);
  // The best of 72 tilts at `step` from `up`, if it is lower. The height is the largest of linear functions of
  // `up` (one per support point), so it has ridges where the contacts change; on a ridge a coarse pattern of
  // tilts sees only ascent in every direction, hence many directions.
  const auto descend = [&](double step) {
    const Vec3 t1 = up.unitOrthogonal(), t2 = up.cross(t1);
    bool moved = false;
    Vec3 best_up = up;
    for (int k = 0; k < 72; ++k) {
      const double a = kPi / 36 * k;
      const Vec3 candidate = (up + step * (std::cos(a) * t1 + std::sin(a) * t2)).normalized();
      const double hc = height(candidate);
      if (hc < h - 1e-12) {
        h = hc;
        best_up = candidate;
        moved = true;
      }
    }
    up = best_up;
    return moved;
  };
  // A pattern search down to 1e-5 rad; each time it stops, probe farther tilts and go on from any that is lower.
  for (int restart = 0; restart < 50; ++restart) {
    for (double step = 0.2; step > 1e-5;)
      if (!descend(step)) step /= 2;
    bool lower = false;
    for (double probe : {0.1, 0.05, 0.02, 0.01, 0.005}) lower = lower || descend(probe);
    if (!lower) break;
  }
  const Eigen::Matrix3d rotation = Eigen::Quaterniond::FromTwoVectors(up, Vec3::UnitZ()).toRotationMatrix();
  for (ToolPart& p : tool.parts) p.pose = at(Vec3::Zero(), rotation) * p.pose;
  tool.center_of_mass = rotation * tool.center_of_mass;
  update_bounds(tool);
  const Vec3 shift(-(tool.aabb_min.x() + tool.aabb_max.x()) / 2, -(tool.aabb_min.y() + tool.aabb_max.y()) / 2,
                   -tool.aabb_min.z());
  for (ToolPart& p : tool.parts) p.pose.translation() += shift;
  tool.center_of_mass += shift;
  update_bounds(tool);
  return rotation;
}

const std::vector<std::string>& tool_categories() {
  static const std::vector<std::string> categories = {"bowl",     "cup",    "hammer", "knife", "ladle",      "mallet",
                                                      "mug",      "pot",    "saw",    "scissors", "scoop",   "shears",
                                                      "shovel",   "spoon",  "tenderizer", "trowel", "turner"};
  return categories;
}

ToolModel build_tool_model(const std::string& category, Rng& rng) {
  ToolModel tool;
  tool.category = category;
  if (category == "knife") {
    build_knife(tool, rng);
  } else if (category == "saw") {
    build_saw(tool, rng);
  } else if (category == "scissors" || category == "shears") {
    build_scissors(tool, rng, category == "shears");
  } else if (category == "hammer" || category == "mallet" || category == "tenderizer") {
    build_pounder(tool, rng, category);
  } else if (category == "spoon" || category == "scoop" || category == "trowel") {
    build_spoon_like(tool, rng, category);
  } else if (category == "shovel" || category == "turner") {
    build_plate_tool(tool, rng, category);
  } else if (category == "ladle") {
    build_ladle(tool, rng);
  } else if (category == "bowl" || category == "cup" || category == "mug" || category == "pot") {
    build_container(tool, rng, category);
  } else {
    throw std::invalid_argument("build_tool_model: unknown category '" + category + "'");
  }
  compute_mass_properties(tool);
  settle_tool(tool);
  return tool;
}

}  // namespace affctx::sim
