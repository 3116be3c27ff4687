#include "sim/unseen_models.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/colour.h"
#include "sim/model_kit.h"

namespace affctx::sim {

namespace {

using namespace kit;

// Ranks of the unseen objects' parts (their own affordance first, secondary uses as UMD's rank tables do).
const std::array<uint8_t, 7> kShaftRanks = ranks_of(kCut, {{kPound, 2}});
const std::array<uint8_t, 7> kBodyRanks = ranks_of(kWrapGrasp, {{kGrasp, 2}, {kSupport, 3}});
const std::array<uint8_t, 7> kMouthRanks = ranks_of(kContain, {{kWrapGrasp, 2}});
const std::array<uint8_t, 7> kPlateRanks = ranks_of(kSupport, {{kContain, 2}});
const std::array<uint8_t, 7> kServerEdgeRanks = ranks_of(kCut, {{kSupport, 2}});

Material glass(Rng& rng) {
  static const Vec3 tints[] = {srgb(70, 120, 70), srgb(120, 75, 40), srgb(200, 210, 205), srgb(60, 90, 140)};
  Material m;
  m.albedo = vary_colour(rng, tints[rng.next() % 4], 0.1);
  m.specular = u(rng, 0.5, 0.9);
  m.shininess = u(rng, 80, 200);
  m.density = kGlass;
  return m;
}

Material aluminium(Rng& rng) {
  Material m = metal(rng);
  m.albedo = vary_colour(rng, Vec3(0.6, 0.6, 0.62), 0.08);
  m.density = kAluminium;
  return m;
}

void build_screwdriver(ToolModel& t, Rng& rng) {
  const double r = u(rng, 0.011, 0.016);
  t.parts.push_back(round_handle(rng, u(rng, 0.08, 0.12), r, r, handle_material(rng)));
  const Material steel = metal(rng);
  const double length = u(rng, 0.06, 0.15), rs = u(rng, 0.0025, 0.004);
  t.parts.push_back(part("shaft", capsule(Vec3(-0.005, 0, r), Vec3(length, 0, r), rs), Pose::Identity(), kCut,
                         kShaftRanks, steel));
  // A flat tip: the shaft flattened to a wedge a little wider than it.
  const double tip = u(rng, 0.008, 0.012);
  const std::vector<Vec2> wedge = {{0, -rs}, {tip, -1.25 * rs}, {tip, 1.25 * rs}, {0, rs}};
  t.parts.push_back(part("tip", prism(wedge, u(rng, 0.0008, 0.0012)), at(Vec3(length, 0, r)), kCut, kShaftRanks,
                         steel));
}

void build_letter_opener(ToolModel& t, Rng& rng) {
  const double r = u(rng, 0.007, 0.010);
  t.parts.push_back(round_handle(rng, u(rng, 0.08, 0.10), r, r, handle_material(rng)));
  t.parts.push_back(part("blade", prism(leaf_outline(u(rng, 0.10, 0.14), u(rng, 0.014, 0.022), 0.008, u(rng, 0.7, 0.95)),
                                        u(rng, 0.0015, 0.0025)),
                         at(Vec3(0, 0, r)), kCut, kBladeRanks, metal(rng)));
}

void build_bottle(ToolModel& t, Rng& rng) {
  const Material m = rng.bernoulli(0.5) ? plastic(rng) : glass(rng);
  const double radius = u(rng, 0.030, 0.042), height = u(rng, 0.12, 0.18), wall = u(rng, 0.0015, 0.003);
  const double neck_r = u(rng, 0.011, 0.015), shoulder = u(rng, 0.03, 0.05), neck_h = u(rng, 0.025, 0.04);
  ToolPart body = part("body", container(radius, radius, height, wall, 0.004), Pose::Identity(), kContain,
                       kContainRanks, m);
  body.outside_affordance = kWrapGrasp;
  body.outside_ranks = kBodyRanks;
  t.parts.push_back(body);
  // The shoulder and the neck are thin-walled too (a solid shoulder would lift the centre of mass so high that
  // the bottle falls over): frusta narrowing to the neck, the neck open at its mouth.
  ToolPart top = part("shoulder", container(radius, neck_r, shoulder, wall, 0.001), at(Vec3(0, 0, height)), kContain,
                      kMouthRanks, m);
  top.outside_affordance = kWrapGrasp;
  top.outside_ranks = kBodyRanks;
  t.parts.push_back(top);
  ToolPart neck = part("neck", container(neck_r, neck_r, neck_h, u(rng, 0.0015, 0.0025), 0.001),
                       at(Vec3(0, 0, height + shoulder)), kContain, kMouthRanks, m);
  neck.outside_affordance = kWrapGrasp;
  neck.outside_ranks = kBodyRanks;
  t.parts.push_back(neck);
}

void build_computer_mouse(ToolModel& t, Rng& rng) {
  const Material m = plastic(rng);
  const double length = u(rng, 0.10, 0.12), width = u(rng, 0.058, 0.068), height = u(rng, 0.033, 0.040);
  t.parts.push_back(part("body", box(Vec3(length / 2, width / 2, height / 2), height / 2 * 0.9),
                         at(Vec3(0, 0, height / 2)), kWrapGrasp, kBodyRanks, m));
  // The wheel between the buttons, near the front, standing 2 mm out of the top.
  const double wheel_r = u(rng, 0.008, 0.010);
  Material rubber = plastic(rng);
  rubber.albedo = Vec3::Constant(u(rng, 0.02, 0.08));
  rubber.density = kRubber;
  t.parts.push_back(part("wheel", cylinder(wheel_r, 0.003, 0.001), at(Vec3(length * 0.25, 0, height + 0.002 - wheel_r), rot_x(kPi / 2)),
                         kWrapGrasp, kBodyRanks, rubber));
}

void build_plate(ToolModel& t, Rng& rng) {
  const Material m = ceramic(rng);
  const double rim = u(rng, 0.10, 0.135), depth = u(rng, 0.015, 0.025), wall = u(rng, 0.003, 0.005);
  const double foot = u(rng, 0.004, 0.007);
  // A spherical cap `depth` deep with rim radius `rim`: the sphere's radius, and the cut below its centre.
  const double r = (rim * rim + depth * depth) / (2 * depth);
  t.parts.push_back(part("well", shell(r, wall, depth - r), at(Vec3(0, 0, r + wall / 2 + foot * 0.5)), kSupport,
                         kPlateRanks, m));
  t.parts.push_back(part("foot", cylinder(rim * u(rng, 0.35, 0.5), foot / 2, 0.001), at(Vec3(0, 0, foot / 2)),
                         kSupport, kPlateRanks, m));
}

void build_jar(ToolModel& t, Rng& rng) {
  const Material m = rng.bernoulli(0.6) ? glass(rng) : ceramic(rng);
  const double top = u(rng, 0.033, 0.048), bottom = top * u(rng, 0.95, 1.05), height = u(rng, 0.08, 0.14);
  const double wall = u(rng, 0.003, 0.005);
  ToolPart w = part("wall", container(bottom, top, height, wall, u(rng, 0.004, 0.008)), Pose::Identity(), kContain,
                    kContainRanks, m);
  w.outside_affordance = kWrapGrasp;
  w.outside_ranks = kWallRanks;
  t.parts.push_back(w);
  const double minor = u(rng, 0.0015, 0.0025);  // the lid's thread, a ring just below the rim
  t.parts.push_back(part("thread", torus_arc(top, minor, kPi), at(Vec3(0, 0, height - 0.006)), kWrapGrasp, kWallRanks, m));
}

void build_can(ToolModel& t, Rng& rng) {
  const Material m = rng.bernoulli(0.5) ? metal(rng) : aluminium(rng);
  const double radius = u(rng, 0.033, 0.05), height = u(rng, 0.09, 0.12), wall = u(rng, 0.001, 0.0015);
  ToolPart w = part("wall", container(radius, radius, height, wall, 0.0015), Pose::Identity(), kContain,
                    kContainRanks, m);
  w.outside_affordance = kWrapGrasp;
  w.outside_ranks = kWallRanks;
  t.parts.push_back(w);
  const double minor = 0.0015;  // the seamed rims, top and bottom
  t.parts.push_back(part("top_rim", torus_arc(radius - minor * 0.5, minor, kPi), at(Vec3(0, 0, height - minor)),
                         kWrapGrasp, kWallRanks, m));
  t.parts.push_back(part("bottom_rim", torus_arc(radius - minor * 0.5, minor, kPi), at(Vec3(0, 0, minor)),
                         kWrapGrasp, kWallRanks, m));
}

// A plate on a neck that climbs to a handle, as UMD's turners (the handle along -x, the plate along +x).
void build_spatula(ToolModel& t, Rng& rng, const std::string& name) {
  const Material grip = handle_material(rng), steel = metal(rng);
  const bool griddle = name == "griddle_turner";
  const double length = griddle ? u(rng, 0.08, 0.11) : u(rng, 0.10, 0.13);
  const double width = griddle ? u(rng, 0.11, 0.15) : u(rng, 0.08, 0.10);
  const double thickness = griddle ? u(rng, 0.001, 0.0018) : u(rng, 0.0015, 0.002);
  std::vector<std::vector<Vec2>> slots;
  const int n_slots = griddle ? 0 : static_cast<int>(rng.uniform_int(2, 3));
  for (int k = 0; k < n_slots; ++k) {
    std::vector<Vec2> slot = rect_outline(length * 0.3, length * 0.85, 0.003);
    for (Vec2& v : slot) v.y() += width * 0.6 * ((k + 0.5) / n_slots - 0.5);
    slots.push_back(slot);
  }
  const std::vector<Vec2> outline = {{0, -0.01}, {0.02, -width / 2}, {length, -width / 2},
                                     {length, width / 2}, {0.02, width / 2}, {0, 0.01}};
  const double neck = griddle ? 0.03 : u(rng, 0.06, 0.10), lift = griddle ? u(rng, 0.012, 0.02) : u(rng, 0.02, 0.03);
  t.parts.push_back(part("blade", prism(outline, thickness, 0, slots), at(Vec3(neck, 0, thickness / 2)), kSupport,
                         kSupportRanks, steel));
  t.parts.push_back(part("neck", capsule(Vec3(-0.005, 0, lift), Vec3(neck + 0.005, 0, thickness / 2), 0.003),
                         Pose::Identity(), kSupport, kSupportRanks, steel));
  if (griddle) {
    t.parts.push_back(flat_handle(u(rng, 0.12, 0.16), u(rng, 0.022, 0.03), 0.01, u(rng, 0.008, 0.012), lift, grip));
  } else {
    const double hr = u(rng, 0.010, 0.013);
    t.parts.push_back(round_handle(rng, u(rng, 0.18, 0.26), hr, lift, grip));
  }
}

// A wedge pointing along +x from its neck, the lower edge (-y) serrated for cutting a slice.
void build_pie_server(ToolModel& t, Rng& rng) {
  const Material grip = handle_material(rng), steel = metal(rng);
  const double length = u(rng, 0.10, 0.12), width = u(rng, 0.055, 0.07), thickness = u(rng, 0.0012, 0.0018);
  const double tip = 0.004, edge = 0.004, end = 0.9 * length;
  const auto edge_y = [&](double x) { return -width / 2 + (width / 2 - tip) * x / length; };
  // The blade and the serrated strip share the line y = edge_y(x) + edge from x = 0 to `end`; past it the
  // blade runs to the tip.
  const std::vector<Vec2> blade = {{0, -width / 2 + edge}, {end, edge_y(end) + edge}, {end, edge_y(end)},
                                   {length, -tip}, {length, tip}, {0, width / 2}};
  std::vector<Vec2> strip = {{0, -width / 2}};
  const int teeth = static_cast<int>(end / 0.003);
  for (int k = 1; k <= teeth; ++k) {
    const double x = end * k / teeth;
    strip.emplace_back(x - end / teeth * 0.5, edge_y(x - end / teeth * 0.5) - 0.0012);
    strip.emplace_back(x, edge_y(x));
  }
  strip.emplace_back(end, edge_y(end) + edge);
  strip.emplace_back(0, -width / 2 + edge);
  const double neck = u(rng, 0.025, 0.04), lift = u(rng, 0.012, 0.02);
  t.parts.push_back(part("blade", prism(blade, thickness), at(Vec3(neck, 0, thickness / 2)), kSupport, kSupportRanks,
                         steel));
  t.parts.push_back(part("edge", prism(strip, thickness), at(Vec3(neck, 0, thickness / 2)), kCut, kServerEdgeRanks,
                         steel));
  t.parts.push_back(part("neck", capsule(Vec3(-0.005, 0, lift), Vec3(neck + 0.004, 0, thickness / 2), 0.0028),
                         Pose::Identity(), kSupport, kSupportRanks, steel));
  const double hr = u(rng, 0.009, 0.012);
  t.parts.push_back(round_handle(rng, u(rng, 0.11, 0.14), hr, lift, grip));
}

}  // namespace

const std::vector<std::string>& unseen_object_names() {
  static const std::vector<std::string> names = {"screwdriver", "bottle",         "computer_mouse", "plate",
                                                 "jar",         "can",            "griddle_turner", "grill_spatula",
                                                 "pie_server",  "letter_opener"};
  return names;
}

bool is_unseen_object(const std::string& name) {
  const auto& names = unseen_object_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

ToolModel build_unseen_model(const std::string& name, Rng& rng) {
  ToolModel tool;
  tool.category = name;
  if (name == "screwdriver") {
    build_screwdriver(tool, rng);
  } else if (name == "letter_opener") {
    build_letter_opener(tool, rng);
  } else if (name == "bottle") {
    build_bottle(tool, rng);
  } else if (name == "computer_mouse") {
    build_computer_mouse(tool, rng);
  } else if (name == "plate") {
    build_plate(tool, rng);
  } else if (name == "jar") {
    build_jar(tool, rng);
  } else if (name == "can") {
    build_can(tool, rng);
  } else if (name == "griddle_turner" || name == "grill_spatula") {
    build_spatula(tool, rng, name);
  } else if (name == "pie_server") {
    build_pie_server(tool, rng);
  } else {
    throw std::invalid_argument("build_unseen_model: unknown unseen object '" + name + "' (one of screwdriver, bottle, "
                                "computer_mouse, plate, jar, can, griddle_turner, grill_spatula, pie_server, "
                                "letter_opener)");
  }
  compute_mass_properties(tool);
  settle_tool(tool);
  return tool;
}

}  // namespace affctx::sim
