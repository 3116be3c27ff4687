// The object models: the 17 UMD categories (sim/tool_model.h), the unseen objects (sim/unseen_models.h), the
// props (sim/props.h) and the kit they are built from (sim/model_kit.h, sim/colour.h): valid affordance ids and
// ranks, plausible metric sizes and masses, the tool frame's conventions, determinism per seed, the mass
// properties and the settling against hand-made models, and the affordance ground truth of a placed object
// (sim/affordance_truth.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/affordance.h"
#include "core/random.h"
#include "sim/affordance_truth.h"
#include "sim/colour.h"
#include "sim/model_kit.h"
#include "sim/props.h"
#include "sim/scene_json.h"
#include "sim/tool_model.h"
#include "sim/unseen_models.h"

namespace affctx::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Pose pose_of(const Vec3& t, const Eigen::Matrix3d& r = Eigen::Matrix3d::Identity()) {
  Pose p = Pose::Identity();
  p.linear() = r;
  p.translation() = t;
  return p;
}

// Everything a model is made of, as text with every double at full precision.
std::string fingerprint(const ToolModel& m) {
  nlohmann::json j;
  j["category"] = m.category;
  j["mass"] = m.mass;
  j["com"] = vec3_to_json(m.center_of_mass);
  j["aabb"] = {vec3_to_json(m.aabb_min), vec3_to_json(m.aabb_max)};
  for (const ToolPart& p : m.parts) {
    nlohmann::json part = tool_part_json(p, Pose::Identity());
    const Material& mat = p.material;
    part["material"] = {vec3_to_json(mat.albedo), mat.specular, mat.shininess, static_cast<int>(mat.texture),
                        mat.texture_strength, mat.texture_scale, vec3_to_json(mat.texture_colour), mat.density};
    j["parts"].push_back(part);
  }
  return j.dump();
}

ToolModel tool_for(const std::string& category, uint64_t seed) {
  Rng rng(seed);
  return build_tool_model(category, rng);
}
ToolModel unseen_for(const std::string& name, uint64_t seed) {
  Rng rng(seed);
  return build_unseen_model(name, rng);
}

// Three instances of every UMD category and unseen object, built once for the tests below.
const std::vector<ToolModel>& all_models() {
  static const std::vector<ToolModel> models = [] {
    std::vector<ToolModel> out;
    for (uint64_t seed : {101, 202, 303}) {
      for (const std::string& c : tool_categories()) out.push_back(tool_for(c, seed));
      for (const std::string& n : unseen_object_names()) out.push_back(unseen_for(n, seed));
    }
    return out;
  }();
  return models;
}

// --- catalogues ---------------------------------------------------------------------------------------------

TEST(ToolModels, CategoriesAreTheSeventeenUmdNamesAlphabetically) {
  const std::vector<std::string> expected = {"bowl",   "cup",    "hammer",  "knife", "ladle", "mallet",
                                             "mug",    "pot",    "saw",     "scissors", "scoop", "shears",
                                             "shovel", "spoon",  "tenderizer", "trowel", "turner"};
  EXPECT_EQ(tool_categories(), expected);
  EXPECT_TRUE(std::is_sorted(tool_categories().begin(), tool_categories().end()));
  Rng rng(1);
  try {
    build_tool_model("teapot", rng);
    ADD_FAILURE() << "an unknown category must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("teapot"), std::string::npos) << e.what();
  }
}

TEST(UnseenModels, NamesAreTheHeadersTenInOrderAndDisjointFromUmd) {
  const std::vector<std::string> expected = {"screwdriver", "bottle",         "computer_mouse", "plate",
                                             "jar",         "can",            "griddle_turner", "grill_spatula",
                                             "pie_server",  "letter_opener"};
  EXPECT_EQ(unseen_object_names(), expected);
  for (const std::string& c : tool_categories()) EXPECT_FALSE(is_unseen_object(c)) << c;
  for (const std::string& p : prop_kinds()) EXPECT_FALSE(is_unseen_object(p)) << p;
  EXPECT_FALSE(is_unseen_object(""));
  EXPECT_FALSE(is_unseen_object("Bottle")) << "names are case-sensitive";
  Rng rng(1);
  try {
    build_unseen_model("knife", rng);
    ADD_FAILURE() << "a UMD category is not an unseen object";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'knife'"), std::string::npos) << e.what();
  }
}

// --- every model --------------------------------------------------------------------------------------------

TEST(ToolModels, PartsCarryValidAffordanceIdsAndRanks) {
  ASSERT_EQ(all_models().size(), 3 * (tool_categories().size() + unseen_object_names().size()));
  for (const ToolModel& m : all_models()) {
    ASSERT_FALSE(m.parts.empty()) << m.category;
    for (const ToolPart& p : m.parts) {
      const std::string what = m.category + " " + p.name;
      EXPECT_FALSE(p.name.empty()) << m.category;
      ASSERT_GE(p.affordance, 1) << what;
      ASSERT_LE(p.affordance, kNumAffordances) << what;
      EXPECT_EQ(std::count(p.ranks.begin(), p.ranks.end(), 1), 1) << what << ": one affordance ranked first";
      EXPECT_EQ(p.ranks[p.affordance - 1], 1) << what;
      for (uint8_t r : p.ranks) EXPECT_LE(r, kNumAffordances) << what;
      if (p.outside_affordance != 0) {
        EXPECT_EQ(p.shape.kind, ShapeKind::kContainer) << what << ": only a container's wall has an outside";
        ASSERT_GE(p.outside_affordance, 1) << what;
        ASSERT_LE(p.outside_affordance, kNumAffordances) << what;
        EXPECT_NE(p.outside_affordance, p.affordance) << what;
        EXPECT_EQ(std::count(p.outside_ranks.begin(), p.outside_ranks.end(), 1), 1) << what;
        EXPECT_EQ(p.outside_ranks[p.outside_affordance - 1], 1) << what;
      }
      EXPECT_TRUE((p.pose.linear().transpose() * p.pose.linear()).isIdentity(1e-9)) << what << ": a rigid pose";
      EXPECT_NEAR(p.pose.linear().determinant(), 1, 1e-9) << what;
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(p.material.albedo[k], 0) << what;
        EXPECT_LE(p.material.albedo[k], 1) << what;
      }
      EXPECT_GE(p.material.density, 500) << what << ": no material lighter than wood";
      EXPECT_LE(p.material.density, 8000) << what << ": nor heavier than steel";
    }
  }
}

TEST(ToolModels, RestInTheToolFrameWithTheirFootprintCentred) {
  for (const ToolModel& m : all_models()) {
    EXPECT_NEAR(m.aabb_min.z(), 0, 1e-9) << m.category << ": the lowest point at z = 0";
    EXPECT_NEAR(m.aabb_min.x() + m.aabb_max.x(), 0, 1e-9) << m.category << ": the footprint centred in x";
    EXPECT_NEAR(m.aabb_min.y() + m.aabb_max.y(), 0, 1e-9) << m.category << ": and in y";
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(m.aabb_max[k], tool_support(m, Vec3::Unit(k)), 1e-12) << m.category << ": the box is the support";
      EXPECT_NEAR(m.aabb_min[k], -tool_support(m, -Vec3::Unit(k)), 1e-12) << m.category;
    }
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(m.center_of_mass[k], m.aabb_min[k]) << m.category << ": the centre of mass is within the box";
      EXPECT_LT(m.center_of_mass[k], m.aabb_max[k]) << m.category;
    }
    // Nothing of the tool lies outside its box: the box's corners and face centres grown by 1 mm are outside.
    const Vec3 centre = (m.aabb_min + m.aabb_max) / 2, half = (m.aabb_max - m.aabb_min) / 2 + Vec3::Constant(0.001);
    for (int k = 0; k < 3; ++k)
      for (int s : {-1, 1}) EXPECT_GT(tool_sdf(m, centre + s * half[k] * Vec3::Unit(k)), 0) << m.category;
  }
}

// The longest side of each model's box (m), from real objects of the kind (UMD's tools, kitchen ware).
TEST(ToolModels, SizesAndMassesAreRealWorld) {
  const std::map<std::string, std::pair<double, double>> longest = {
      {"bowl", {0.10, 0.20}},       {"cup", {0.07, 0.13}},         {"hammer", {0.18, 0.40}},
      {"knife", {0.15, 0.40}},      {"ladle", {0.25, 0.42}},       {"mallet", {0.18, 0.40}},
      {"mug", {0.08, 0.16}},        {"pot", {0.13, 0.22}},         {"saw", {0.25, 0.50}},
      {"scissors", {0.08, 0.22}},   {"scoop", {0.14, 0.30}},       {"shears", {0.15, 0.32}},
      {"shovel", {0.22, 0.45}},     {"spoon", {0.12, 0.25}},       {"tenderizer", {0.14, 0.30}},
      {"trowel", {0.20, 0.35}},     {"turner", {0.20, 0.35}},      {"screwdriver", {0.12, 0.30}},
      {"bottle", {0.15, 0.28}},     {"computer_mouse", {0.09, 0.13}}, {"plate", {0.19, 0.28}},
      {"jar", {0.08, 0.15}},        {"can", {0.09, 0.13}},         {"griddle_turner", {0.20, 0.35}},
      {"grill_spatula", {0.28, 0.50}}, {"pie_server", {0.20, 0.32}}, {"letter_opener", {0.17, 0.26}}};
  std::set<std::string> seen;
  for (const ToolModel& m : all_models()) {
    ASSERT_TRUE(longest.count(m.category)) << m.category;
    seen.insert(m.category);
    const Vec3 size = m.aabb_max - m.aabb_min;
    EXPECT_GE(size.maxCoeff(), longest.at(m.category).first) << m.category;
    EXPECT_LE(size.maxCoeff(), longest.at(m.category).second) << m.category;
    EXPECT_GT(size.minCoeff(), 0.001) << m.category << ": no model is flatter than a millimetre";
    // No denser than steel filling its whole box, no lighter than a gram.
    EXPECT_LE(m.mass, size.prod() * kit::kSteel) << m.category;
    EXPECT_GT(m.mass, 0.001) << m.category;
  }
  EXPECT_EQ(seen.size(), longest.size());
}

// --- determinism --------------------------------------------------------------------------------------------

TEST(ToolModels, AModelIsAFunctionOfItsSeed) {
  for (const std::string& c : tool_categories()) {
    Rng a(77), b(77);
    const ToolModel ma = build_tool_model(c, a), mb = build_tool_model(c, b);
    EXPECT_EQ(fingerprint(ma), fingerprint(mb)) << c;
    EXPECT_EQ(a.state(), b.state()) << c << ": the same draws from the generator";
    EXPECT_NE(fingerprint(ma), fingerprint(tool_for(c, 78))) << c << ": another seed, another instance";
  }
  for (const std::string& n : unseen_object_names()) {
    Rng a(77), b(77);
    const ToolModel ma = build_unseen_model(n, a), mb = build_unseen_model(n, b);
    EXPECT_EQ(fingerprint(ma), fingerprint(mb)) << n;
    EXPECT_EQ(a.state(), b.state()) << n;
    EXPECT_NE(fingerprint(ma), fingerprint(unseen_for(n, 78))) << n;
  }
}

// --- mass, settling, distance and support against hand-made models -----------------------------------------

ToolPart simple_part(const std::string& name, const Shape& shape, const Pose& pose, int affordance, double density) {
  ToolPart p;
  p.name = name;
  p.shape = shape;
  p.pose = pose;
  p.affordance = affordance;
  p.ranks = kit::ranks_of(affordance, {});
  p.material.density = density;
  return p;
}

TEST(ToolModels, MassPropertiesOfABoxAndACapsule) {
  ToolModel block;
  block.parts.push_back(simple_part("block", box(Vec3(0.05, 0.025, 0.01)), pose_of(Vec3(0.1, -0.02, 0.03)), 5, 1000));
  compute_mass_properties(block);
  EXPECT_NEAR(block.mass, 0.1 * 0.05 * 0.02 * 1000, 1e-3 * block.mass) << "a box fills its grid exactly";
  EXPECT_LT((block.center_of_mass - Vec3(0.1, -0.02, 0.03)).norm(), 1e-6);

  const double r = 0.01, length = 0.1;
  ToolModel tool = block;
  tool.parts.push_back(simple_part("rod", capsule(Vec3(-length / 2, 0, 0), Vec3(length / 2, 0, 0), r),
                                   pose_of(Vec3(-0.1, 0, 0.01), kit::rot_z(kPi / 2)), 1, 7800));
  compute_mass_properties(tool);
  const double rod = (kPi * r * r * length + 4.0 / 3 * kPi * r * r * r) * 7800;
  EXPECT_NEAR(tool.mass, block.mass + rod, 0.06 * rod) << "the rod's volume on a grid of 3 mm or finer";
  // The centre of mass weights each part's centroid by its mass (the rod's as sampled: the total less the block).
  const double rod_sampled = tool.mass - block.mass;
  const Vec3 com = (block.mass * Vec3(0.1, -0.02, 0.03) + rod_sampled * Vec3(-0.1, 0, 0.01)) / tool.mass;
  EXPECT_LT((tool.center_of_mass - com).norm(), 1e-9);
}

TEST(ToolModels, SettlingLeavesALyingPlateAndTopplesATallBlock) {
  // A plate lying on its largest face, off centre: only moved so that it rests on z = 0, centred.
  ToolModel plate;
  plate.parts.push_back(simple_part("plate", box(Vec3(0.05, 0.03, 0.01)), pose_of(Vec3(0.2, 0.1, 0.3)), 6, 1000));
  compute_mass_properties(plate);
  const Eigen::Matrix3d none = settle_tool(plate);
  EXPECT_TRUE(none.isIdentity(1e-9)) << none;
  EXPECT_LT((plate.parts[0].pose.translation() - Vec3(0, 0, 0.01)).norm(), 1e-9);
  EXPECT_LT((plate.center_of_mass - Vec3(0, 0, 0.01)).norm(), 1e-6);
  EXPECT_LT((plate.aabb_max - Vec3(0.05, 0.03, 0.02)).norm(), 1e-9);

  // A tall block tilted 30 degrees, past its tipping angle (11 degrees): it falls onto a long side.
  ToolModel post;
  const Eigen::Matrix3d tilt = kit::rot_x(kPi / 6);
  post.parts.push_back(simple_part("post", box(Vec3(0.01, 0.01, 0.05)), pose_of(Vec3::Zero(), tilt), 5, 1000));
  compute_mass_properties(post);
  const Eigen::Matrix3d rotation = settle_tool(post);
  EXPECT_TRUE((rotation.transpose() * rotation).isIdentity(1e-9));
  EXPECT_NEAR(rotation.determinant(), 1, 1e-9);
  EXPECT_TRUE(post.parts[0].pose.linear().isApprox(rotation * tilt, 1e-12)) << "the rotation returned is the one applied";
  EXPECT_NEAR(post.aabb_max.z() - post.aabb_min.z(), 0.02, 1e-4) << "lying on a 2 x 10 cm side";
  EXPECT_NEAR(post.aabb_min.z(), 0, 1e-9);
  EXPECT_NEAR(post.center_of_mass.z(), 0.01, 1e-4);
  EXPECT_NEAR(std::abs((post.parts[0].pose.linear() * Vec3::UnitZ()).z()), 0, 1e-3) << "its long axis horizontal";
}

TEST(ToolModels, ToolDistanceAndSupportAreOverItsParts) {
  ToolModel tool;
  tool.parts.push_back(simple_part("a", box(Vec3(0.05, 0.02, 0.01)), pose_of(Vec3::Zero()), 1, 1000));
  tool.parts.push_back(
      simple_part("b", box(Vec3(0.03, 0.01, 0.01)), pose_of(Vec3(0.2, 0, 0), kit::rot_z(kPi / 4)), 2, 1000));
  int part = -1;
  EXPECT_NEAR(tool_sdf(tool, Vec3(0.07, 0, 0), &part), 0.02, 1e-12);
  EXPECT_EQ(part, 0);
  EXPECT_NEAR(tool_sdf(tool, Vec3(0.2, 0, 0), &part), -0.01, 1e-12) << "inside b";
  EXPECT_EQ(part, 1);
  const Vec3 beside_b = Vec3(0.2, 0, 0) + 0.05 * Vec3(-1, 1, 0).normalized();  // along b's own y axis
  EXPECT_NEAR(tool_sdf(tool, beside_b, &part), 0.04, 1e-12);
  EXPECT_EQ(part, 1);
  EXPECT_NEAR(tool_sdf(tool, Vec3(0, 0, 0.5)), 0.49, 1e-12);
  // Support: b's corner reaches (0.03 + 0.01) / sqrt 2 beyond its centre along x.
  EXPECT_NEAR(tool_support(tool, Vec3::UnitX()), 0.2 + 0.04 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(tool_support(tool, -Vec3::UnitX()), 0.05, 1e-12);
  EXPECT_NEAR(tool_support(tool, Vec3::UnitY()), 0.04 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(tool_support(tool, Vec3::UnitZ()), 0.01, 1e-12);
}

TEST(ToolModels, PartLabelAtTellsAWallsOutsideFromItsInside) {
  ToolPart wall = simple_part("wall", container(0.03, 0.04, 0.09, 0.004, 0.006),
                              pose_of(Vec3(0.1, 0.2, 0.0), kit::rot_z(0.7)), kContain, 1000);
  wall.outside_affordance = kWrapGrasp;
  wall.outside_ranks = kit::ranks_of(kWrapGrasp, {{kGrasp, 2}});
  const auto outer = [](double z) { return 0.03 + 0.01 * z / 0.09; };
  const std::array<uint8_t, 7>* ranks = nullptr;
  EXPECT_EQ(part_label_at(wall, wall.pose * Vec3(outer(0.05), 0, 0.05), &ranks), kWrapGrasp);
  EXPECT_EQ(ranks, &wall.outside_ranks);
  EXPECT_EQ(part_label_at(wall, wall.pose * Vec3(0, outer(0.05) - 0.004, 0.05), &ranks), kContain);
  EXPECT_EQ(ranks, &wall.ranks);
  EXPECT_EQ(part_label_at(wall, wall.pose * Vec3(0, 0, 0.006), nullptr), kContain) << "the floor's top";
  // Without an outside affordance, or for another kind, the part's own label everywhere.
  ToolPart plain = wall;
  plain.outside_affordance = 0;
  EXPECT_EQ(part_label_at(plain, plain.pose * Vec3(outer(0.05), 0, 0.05), &ranks), kContain);
  EXPECT_EQ(ranks, &plain.ranks);
  const ToolPart blade = simple_part("blade", box(Vec3(0.05, 0.01, 0.001)), Pose::Identity(), kCut, 7800);
  EXPECT_EQ(part_label_at(blade, Vec3(0.05, 0, 0), &ranks), kCut);
}

// --- the kit ------------------------------------------------------------------------------------------------

TEST(ModelKit, RanksOfPutThePrimaryFirst) {
  const auto r = kit::ranks_of(kScoop, {{kContain, 2}, {kSupport, 3}});
  const std::array<uint8_t, 7> expected = {0, 0, 1, 2, 0, 3, 0};
  EXPECT_EQ(r, expected);
  for (const auto* table : {&kit::kHandleRanks, &kit::kLoopRanks, &kit::kBladeRanks, &kit::kScoopRanks,
                            &kit::kPoundRanks, &kit::kSupportRanks, &kit::kContainRanks, &kit::kWallRanks,
                            &kit::kRimRanks})
    EXPECT_EQ(std::count(table->begin(), table->end(), 1), 1);
  EXPECT_EQ(kit::kHandleRanks[kGrasp - 1], 1);
  EXPECT_EQ(kit::kBladeRanks[kCut - 1], 1);
  EXPECT_EQ(kit::kWallRanks[kWrapGrasp - 1], 1);
}

TEST(ModelKit, MaterialsHaveTheirKindsDensityAndAValidAlbedo) {
  Rng rng(5);
  const auto valid = [](const Material& m) {
    return m.albedo.minCoeff() >= 0.0 && m.albedo.maxCoeff() <= 1.0 && m.specular >= 0 && m.shininess > 0;
  };
  std::set<double> handle_densities, utensil_densities;
  for (int i = 0; i < 200; ++i) {
    const Material p = kit::plastic(rng), w = kit::wood(rng), m = kit::metal(rng), d = kit::dark_metal(rng),
                   c = kit::ceramic(rng), h = kit::handle_material(rng), u = kit::utensil(rng);
    EXPECT_EQ(p.density, kit::kPlastic);
    EXPECT_EQ(w.density, kit::kWood);
    EXPECT_EQ(w.texture, Texture::kWoodGrain);
    EXPECT_EQ(m.density, kit::kSteel);
    EXPECT_EQ(m.texture, Texture::kBrushed);
    EXPECT_EQ(d.density, kit::kSteel);
    EXPECT_EQ(c.density, kit::kCeramic);
    for (const Material* x : {&p, &w, &m, &d, &c, &h, &u}) EXPECT_TRUE(valid(*x));
    handle_densities.insert(h.density);
    utensil_densities.insert(u.density);
  }
  EXPECT_EQ(handle_densities, (std::set<double>{kit::kWood, kit::kPlastic, kit::kRubber}));
  EXPECT_EQ(utensil_densities, (std::set<double>{kit::kSteel, kit::kPlastic}));
  const Material s = kit::surface(Vec3(0.2, 0.3, 0.4), Texture::kStripes, 0.5, 0.02, 0.1);
  EXPECT_EQ(s.albedo, Vec3(0.2, 0.3, 0.4));
  EXPECT_EQ(s.texture, Texture::kStripes);
  EXPECT_EQ(s.texture_strength, 0.5);
  EXPECT_EQ(s.texture_scale, 0.02);
  EXPECT_EQ(s.specular, 0.1);
  Rng a(9), b(9);
  EXPECT_EQ(kit::ceramic(a).albedo, kit::ceramic(b).albedo) << "drawn from the seed";
}

TEST(ModelKit, PosesAndRotations) {
  EXPECT_LT((kit::rot_z(kPi / 2) * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
  EXPECT_LT((kit::rot_x(kPi / 2) * Vec3::UnitY() - Vec3::UnitZ()).norm(), 1e-15);
  EXPECT_LT((kit::rot_y(kPi / 2) * Vec3::UnitZ() - Vec3::UnitX()).norm(), 1e-15);
  const Pose p = kit::at(Vec3(1, 2, 3), kit::rot_z(kPi / 2));
  EXPECT_LT((p * Vec3(1, 0, 0) - Vec3(1, 3, 3)).norm(), 1e-15);
  EXPECT_TRUE(kit::at(Vec3(1, 2, 3)).linear().isIdentity());
  const ToolPart part = kit::part("x", box(Vec3::Constant(0.01)), p, kPound, kit::kPoundRanks, Material{});
  EXPECT_EQ(part.name, "x");
  EXPECT_EQ(part.affordance, kPound);
  EXPECT_EQ(part.ranks, kit::kPoundRanks);
  EXPECT_EQ(part.outside_affordance, 0);
  EXPECT_TRUE(part.pose.isApprox(p));
}

double signed_area(const std::vector<Vec2>& v) {
  double a = 0;
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) a += v[j].x() * v[i].y() - v[i].x() * v[j].y();
  return a / 2;
}

TEST(ModelKit, HandlesAndOutlinesHaveTheirStatedExtents) {
  Rng rng(3);
  const double length = 0.12, radius = 0.011, z = 0.02;
  const ToolPart round = kit::round_handle(rng, length, radius, z, Material{});
  EXPECT_EQ(round.shape.kind, ShapeKind::kRoundCone);
  EXPECT_EQ(round.affordance, kGrasp);
  EXPECT_NEAR(-support(round.shape, -Vec3::UnitX()), -length + radius - round.shape.ra, 1e-12);
  EXPECT_NEAR(support(round.shape, Vec3::UnitX()), 0.5 * radius, 1e-12) << "its end just past the origin";
  EXPECT_NEAR(round.shape.rb, radius, 1e-15);
  EXPECT_GE(round.shape.ra, 0.8 * radius - 1e-15) << "slightly tapered";
  EXPECT_LE(round.shape.ra, 1.1 * radius + 1e-15);
  EXPECT_NEAR(round.shape.a.z(), z, 1e-15);
  EXPECT_NEAR(round.shape.b.z(), z, 1e-15);

  const ToolPart flat = kit::flat_handle(0.13, 0.02, 0.006, 0.003, 0.01, Material{});
  EXPECT_EQ(flat.shape.kind, ShapeKind::kPrism);
  EXPECT_EQ(flat.affordance, kGrasp);
  EXPECT_NEAR(flat.pose.translation().z(), 0.01, 1e-15);
  EXPECT_NEAR(-support(flat.shape, -Vec3::UnitX()), -0.13, 1e-12) << "from -length";
  EXPECT_NEAR(support(flat.shape, Vec3::UnitX()), 0.0, 1e-12) << "to the origin";
  EXPECT_NEAR(support(flat.shape, Vec3::UnitY()), 0.01, 1e-12) << "widening to the width";
  EXPECT_NEAR(support(flat.shape, Vec3::UnitZ()), 0.0015, 1e-12);
  // A half disc of the width's diameter at -0.12, then a taper from the width to the 6 mm neck at the origin.
  EXPECT_NEAR(std::abs(signed_area(flat.shape.polygon)), kPi * 0.01 * 0.01 / 2 + 0.12 * (0.02 + 0.006) / 2, 1e-5);

  const std::vector<Vec2> leaf = kit::leaf_outline(0.15, 0.08, 0.012, 0.8);
  double x_max = -1, y_max = -1;
  for (const Vec2& v : leaf) {
    x_max = std::max(x_max, v.x());
    y_max = std::max(y_max, std::abs(v.y()));
    EXPECT_GE(v.x(), 0.0);
  }
  EXPECT_NEAR(x_max, 0.15, 1e-12);
  EXPECT_LE(y_max, 0.04 + 1e-12) << "at most the width";
  EXPECT_GT(y_max, 0.038) << "and nearly that";
  EXPECT_GT(signed_area(leaf), 0) << "counter-clockwise, as shape.h asks of a prism's polygon";
  for (size_t i = 0; i < leaf.size(); ++i) {
    const Vec2 mirror(leaf[i].x(), -leaf[i].y());
    double nearest = 1e9;
    for (const Vec2& w : leaf) nearest = std::min(nearest, (w - mirror).norm());
    EXPECT_LT(nearest, 1e-12) << "symmetric about the x axis";
  }
  const std::vector<Vec2> rect = kit::rect_outline(0.01, 0.05, 0.002);
  ASSERT_EQ(rect.size(), 4u);
  EXPECT_NEAR(signed_area(rect), 0.04 * 0.004, 1e-15);
}

TEST(Colour, SrgbAndVariation) {
  EXPECT_EQ(srgb(0, 0, 0), Vec3::Zero());
  EXPECT_LT((srgb(255, 255, 255) - Vec3::Ones()).norm(), 1e-15);
  EXPECT_NEAR(srgb(128, 0, 0).x(), std::pow(128 / 255.0, 2.2), 1e-15);
  EXPECT_NEAR(srgb(0, 64, 0).y(), 0.04777, 1e-4) << "gamma 2.2: dark sRGB is darker still in linear light";
  Rng rng(2);
  const Vec3 base(0.5, 0.02, 0.9);
  for (int i = 0; i < 500; ++i) {
    const Vec3 v = vary_colour(rng, base, 0.2);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(v[k], 0.003);
      EXPECT_LE(v[k], 0.95);
      EXPECT_GE(v[k], std::min(0.95, base[k] * 0.8) - 1e-15);
      EXPECT_LE(v[k], std::max(0.003, std::min(0.95, base[k] * 1.2)) + 1e-15);
    }
  }
  Rng a(4), b(4);
  EXPECT_EQ(vary_colour(a, base, 0.1), vary_colour(b, base, 0.1));
}

// --- props --------------------------------------------------------------------------------------------------

TEST(Props, KindsBuildInTheToolFrameAndAreAFunctionOfTheirSeed) {
  EXPECT_EQ(prop_kinds(), (std::vector<std::string>{"peg", "string", "beans"}));
  const std::map<std::string, int> task = {{"peg", kPound}, {"string", kCut}, {"beans", kScoop}};
  for (const std::string& kind : prop_kinds()) {
    for (uint64_t seed : {3, 4}) {
      Rng a(seed), b(seed);
      const PropModel p = build_prop(kind, a), q = build_prop(kind, b);
      EXPECT_EQ(fingerprint(p.model), fingerprint(q.model)) << kind;
      EXPECT_EQ(p.target, q.target) << kind;
      EXPECT_EQ(a.state(), b.state()) << kind;
      EXPECT_EQ(p.kind, kind);
      EXPECT_EQ(p.model.category, kind);
      EXPECT_EQ(p.task_affordance, task.at(kind));
      const ToolModel& m = p.model;
      EXPECT_NEAR(m.aabb_min.z(), 0, 1e-12) << kind << ": resting on z = 0";
      EXPECT_NEAR(m.aabb_min.x() + m.aabb_max.x(), 0, 1e-12) << kind << ": footprint centred";
      EXPECT_NEAR(m.aabb_min.y() + m.aabb_max.y(), 0, 1e-12) << kind;
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(m.aabb_max[k], tool_support(m, Vec3::Unit(k)), 1e-12) << kind;
        EXPECT_NEAR(m.aabb_min[k], -tool_support(m, -Vec3::Unit(k)), 1e-12) << kind;
        EXPECT_GE(p.target[k], m.aabb_min[k] - 1e-9) << kind << ": the target is on the prop";
        EXPECT_LE(p.target[k], m.aabb_max[k] + 1e-9) << kind;
      }
      EXPECT_GT(m.mass, 0.005) << kind;
      EXPECT_LT(m.mass, 1.0) << kind;
      const Vec3 size = m.aabb_max - m.aabb_min;
      EXPECT_GT(size.maxCoeff(), 0.03) << kind;
      EXPECT_LT(size.maxCoeff(), 0.3) << kind;
      for (const ToolPart& part : m.parts) {
        EXPECT_EQ(part.affordance, 0) << kind << " " << part.name;
        EXPECT_EQ(part.outside_affordance, 0) << kind << " " << part.name;
        EXPECT_EQ(std::count(part.ranks.begin(), part.ranks.end(), 0), 7) << kind << ": no ranks";
      }
    }
    Rng three(3), five(5);
    EXPECT_NE(fingerprint(build_prop(kind, three).model), fingerprint(build_prop(kind, five).model))
        << kind << ": another seed, another prop";
  }
  Rng rng(1);
  try {
    build_prop("anvil", rng);
    ADD_FAILURE() << "an unknown prop must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("anvil"), std::string::npos) << e.what();
  }
}

// --- affordance truth ---------------------------------------------------------------------------------------

// A hand-made object: a 10 x 4 x 2 cm handle (grasp) meeting a 6 x 4 x 1 cm blade (cut) at x = 0.05, the blade
// reaching 1 cm into the handle.
ToolModel handle_and_blade() {
  ToolModel m;
  m.category = "test";
  m.parts.push_back(simple_part("handle", box(Vec3(0.05, 0.02, 0.01)), pose_of(Vec3(0, 0, 0.01)), kGrasp, 700));
  m.parts.push_back(simple_part("blade", box(Vec3(0.03, 0.02, 0.005)), pose_of(Vec3(0.07, 0, 0.005)), kCut, 7800));
  return m;
}

TEST(AffordanceTruth, DistanceAndLabelOfWorldPoints) {
  const ToolModel m = handle_and_blade();
  const Pose world = pose_of(Vec3(0.3, -0.1, 0.0), kit::rot_z(1.1));
  EXPECT_NEAR(object_distance(m, world, world * Vec3(0, 0, 0.01)), -0.01, 1e-12) << "the handle's centre";
  EXPECT_NEAR(object_distance(m, world, world * Vec3(0, 0, 0.05)), 0.03, 1e-12);
  EXPECT_NEAR(object_distance(m, world, world * Vec3(0.12, 0, 0.005)), 0.02, 1e-12) << "beyond the blade's tip";
  EXPECT_NEAR(object_distance(m, world, Vec3(0, 0, 0.01)), tool_sdf(m, world.inverse() * Vec3(0, 0, 0.01)), 1e-15);

  EXPECT_EQ(affordance_at(m, world, world * Vec3(0, 0, 0.02), 1e-6), kGrasp) << "the handle's top";
  EXPECT_EQ(affordance_at(m, world, world * Vec3(0.09, 0, 0.01), 1e-6), kCut) << "the blade's top";
  EXPECT_EQ(affordance_at(m, world, world * Vec3(0.1, 0.0, 0.005), 1e-6), kCut) << "the blade's tip";
  EXPECT_EQ(affordance_at(m, world, world * Vec3(0, 0, 0.021), 0.0005), 0) << "1 mm off, half a mm tolerance";
  EXPECT_EQ(affordance_at(m, world, world * Vec3(0, 0, 0.021), 0.002), kGrasp) << "1 mm off, 2 mm tolerance";
  EXPECT_EQ(affordance_at(m, world, world * Vec3(0, 0, 0.01), 0.002), 0) << "deep inside is not on the surface";
  EXPECT_EQ(affordance_at(m, world, Vec3(5, 5, 5), 0.01), 0);
  Rng rng(1);
  const PropModel peg = build_prop("peg", rng);
  EXPECT_EQ(affordance_at(peg.model, world, world * peg.target, 0.001), 0) << "props carry none";
}

TEST(AffordanceTruth, RegionsSampleTheOuterSurfaceByLabel) {
  const ToolModel m = handle_and_blade();
  const Pose world = pose_of(Vec3(0.3, -0.1, 0.0), kit::rot_z(1.1));
  const double spacing = 0.003;
  const std::vector<AffordanceRegion> regions = affordance_regions(m, world, spacing);
  ASSERT_EQ(regions.size(), 2u);
  EXPECT_EQ(regions[0].affordance, kGrasp) << "in label order";
  EXPECT_EQ(regions[1].affordance, kCut);
  const Pose object = world.inverse();
  for (const AffordanceRegion& r : regions) {
    ASSERT_FALSE(r.points.empty());
    Vec3 sum = Vec3::Zero(), lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
    for (const Vec3& p : r.points) {
      EXPECT_LT(std::abs(object_distance(m, world, p)), 1e-5) << "on the surface";
      // The region's label is the nearest part's, except where the two parts' faces meet (both within 0.1 mm).
      const Vec3 local = object * p;
      const bool on_both = std::abs(sdf(m.parts[0].shape, m.parts[0].pose.inverse() * local)) < 1e-4 &&
                           std::abs(sdf(m.parts[1].shape, m.parts[1].pose.inverse() * local)) < 1e-4;
      if (!on_both) {
        EXPECT_EQ(affordance_at(m, world, p, 1e-5), r.affordance) << "with the region's label";
      }
      const Vec3 q = object * p;
      EXPECT_FALSE(r.affordance == kGrasp && q.x() > 0.04 && std::abs(q.y()) < 0.0199 && q.z() > 1e-4 &&
                   q.z() < 0.0099)
          << "the part of the handle's surface inside the blade is not outer surface: " << q.transpose();
      sum += p;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    EXPECT_LT((r.centroid - sum / static_cast<double>(r.points.size())).norm(), 1e-12);
    EXPECT_LT((r.aabb_min - lo).norm(), 1e-15);
    EXPECT_LT((r.aabb_max - hi).norm(), 1e-15);
  }
  // The blade's exposed surface (not its 1 cm inside the handle): its bounding box spans x 0.05..0.1.
  // The centroid of the blade's exposed surface (top from x = 0.05, bottom and sides from 0.04, the tip at 0.1).
  EXPECT_NEAR((object * regions[1].centroid).x(), 0.074, 0.004);
  EXPECT_NEAR((object * regions[0].centroid).x(), 0.0, 0.006) << "the handle's, about its middle";
  // Every part of the surface has a sample within about the spacing.
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    // A random point on the handle's top face or the blade's top face.
    const bool blade = i % 2;
    const Vec3 q = blade ? Vec3(rng.uniform(0.05, 0.1), rng.uniform(-0.02, 0.02), 0.01)
                         : Vec3(rng.uniform(-0.05, 0.05), rng.uniform(-0.02, 0.02), 0.02);
    double nearest = 1e9;
    for (const Vec3& p : regions[blade ? 1 : 0].points) nearest = std::min(nearest, (object * p - q).norm());
    EXPECT_LT(nearest, 1.5 * spacing) << (blade ? "blade" : "handle") << " at " << q.transpose();
  }
  // The regions move with the object.
  const std::vector<AffordanceRegion> at_origin = affordance_regions(m, Pose::Identity(), spacing);
  ASSERT_EQ(at_origin.size(), regions.size());
  for (size_t k = 0; k < regions.size(); ++k) {
    ASSERT_EQ(at_origin[k].points.size(), regions[k].points.size());
    for (size_t i = 0; i < regions[k].points.size(); ++i)
      EXPECT_LT((world * at_origin[k].points[i] - regions[k].points[i]).norm(), 1e-12);
  }
  Rng prop_rng(2);
  EXPECT_TRUE(affordance_regions(build_prop("string", prop_rng).model, world, spacing).empty()) << "props have none";
}

TEST(AffordanceTruth, AContainersRegionsAreItsInsideAndOutside) {
  const ToolModel cup = tool_for("cup", 12);
  const std::vector<AffordanceRegion> regions = affordance_regions(cup, Pose::Identity(), 0.004);
  ASSERT_EQ(regions.size(), 2u);
  EXPECT_EQ(regions[0].affordance, kContain);
  EXPECT_EQ(regions[1].affordance, kWrapGrasp);
  EXPECT_NEAR(regions[1].aabb_min.z(), 0, 0.002) << "the bottom is outside";
  EXPECT_GT(regions[0].aabb_min.z(), 0.003) << "the inside starts at the floor's top";
  EXPECT_GT(regions[0].points.size(), 100u);
  EXPECT_GT(regions[1].points.size(), 100u);
}

}  // namespace
}  // namespace affctx::sim
