// Where things rest on the table (sim/placement.h) and the table-top scenes built on it (sim/tabletop.h):
// footprint geometry against hand-computed cases and exact rectangle distances, the placer's guarantees (no two
// footprints closer than the margin, all within the table less the margin, fixed poses kept, failures named,
// determinism per seed), and the same guarantees checked on the placed objects' own geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/random.h"
#include "sim/placement.h"
#include "sim/tabletop.h"
#include "sim/unseen_models.h"

namespace affctx::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// --- exact 2D geometry of rectangles, written here independently of sim/ --------------------------------------

Vec2 to_local(const Footprint& f, const Vec2& p) {
  const Vec2 d = p - f.centre;
  return {d.x() * std::cos(f.yaw) + d.y() * std::sin(f.yaw), -d.x() * std::sin(f.yaw) + d.y() * std::cos(f.yaw)};
}

// Signed distance of a point to a rectangle (negative inside).
double rect_distance(const Footprint& f, const Vec2& p) {
  const Vec2 q = to_local(f, p).cwiseAbs() - f.half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const auto cross = [](const Vec2& u, const Vec2& v) { return u.x() * v.y() - u.y() * v.x(); };
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a), d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

// The Euclidean distance between two rectangles, 0 when they touch or overlap.
double footprint_gap(const Footprint& a, const Footprint& b) {
  const auto ca = a.corners(), cb = b.corners();
  for (int i = 0; i < 4; ++i) {
    if (rect_distance(b, ca[i]) <= 0 || rect_distance(a, cb[i]) <= 0) return 0;
    for (int j = 0; j < 4; ++j)
      if (segments_cross(ca[i], ca[(i + 1) % 4], cb[j], cb[(j + 1) % 4])) return 0;
  }
  double best = 1e9;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      best = std::min(best, segment_distance(ca[i], cb[j], cb[(j + 1) % 4]));
      best = std::min(best, segment_distance(cb[i], ca[j], ca[(j + 1) % 4]));
    }
  return best;
}

// How far the rectangle reaches from the origin along x and y.
Vec2 reach(const Footprint& f) {
  Vec2 r(0, 0);
  for (const Vec2& c : f.corners()) r = r.cwiseMax(c.cwiseAbs());
  return r;
}

// --- Footprint and its predicates ---------------------------------------------------------------------------

TEST(Footprint, CornersTurnWithTheYaw) {
  const Footprint f{Vec2(1, 2), 0, Vec2(0.3, 0.1)};
  const auto c = f.corners();
  EXPECT_LT((c[0] - Vec2(0.7, 1.9)).norm(), 1e-15);
  EXPECT_LT((c[1] - Vec2(1.3, 1.9)).norm(), 1e-15);
  EXPECT_LT((c[2] - Vec2(1.3, 2.1)).norm(), 1e-15);
  EXPECT_LT((c[3] - Vec2(0.7, 2.1)).norm(), 1e-15);
  const Footprint turned{Vec2(1, 2), kPi / 2, Vec2(0.3, 0.1)};
  const auto t = turned.corners();
  EXPECT_LT((t[0] - Vec2(1.1, 1.7)).norm(), 1e-15) << "its own x axis now along the world's y";
  EXPECT_LT((t[2] - Vec2(0.9, 2.3)).norm(), 1e-15);
  // Counter-clockwise, centred on the centre.
  double area = 0;
  Vec2 mean = Vec2::Zero();
  for (int i = 0; i < 4; ++i) {
    const Vec2 &p = t[i], &q = t[(i + 1) % 4];
    area += (p.x() * q.y() - q.x() * p.y()) / 2;
    mean += p / 4;
  }
  EXPECT_NEAR(area, 4 * 0.3 * 0.1, 1e-12);
  EXPECT_LT((mean - turned.centre).norm(), 1e-15);
}

// The margin is the least gap between the two (placement.h's "each grown by margin" reads as each grown by half
// of it: place_footprints and tabletop.h's margin_m are "the least gap between two footprints").
TEST(Footprint, OverlapIsAGapSmallerThanTheMargin) {
  const Footprint a{Vec2(0, 0), 0, Vec2(0.1, 0.05)};
  const Footprint b{Vec2(0.25, 0.02), 0, Vec2(0.1, 0.05)};  // a gap of 5 cm along x
  EXPECT_FALSE(footprints_overlap(a, b, 0.0));
  EXPECT_FALSE(footprints_overlap(a, b, 0.049));
  EXPECT_TRUE(footprints_overlap(a, b, 0.051));
  EXPECT_FALSE(footprints_overlap(b, a, 0.049)) << "symmetric";
  EXPECT_TRUE(footprints_overlap(b, a, 0.051));
  const Footprint inside{Vec2(0.01, 0.0), 0.3, Vec2(0.02, 0.01)};
  EXPECT_TRUE(footprints_overlap(a, inside, 0.0)) << "one within the other";
  // A diamond beyond a's corner (1.24 cm from it): their bounding boxes overlap, they do not (separated along the
  // diagonal, the diamond's own axis). Grown by 5 mm each, they still do not.
  const Footprint diamond{Vec2(0.13, 0.08), kPi / 4, Vec2(0.03, 0.03)};
  EXPECT_NEAR(footprint_gap(a, diamond), 0.03 * std::sqrt(2.0) - 0.03, 1e-12);
  EXPECT_GT(0.1, 0.13 - 0.03 * std::sqrt(2.0)) << "the bounding boxes overlap in x";
  EXPECT_GT(0.05, 0.08 - 0.03 * std::sqrt(2.0)) << "and in y";
  EXPECT_FALSE(footprints_overlap(a, diamond, 0.0));
  EXPECT_FALSE(footprints_overlap(a, diamond, 0.01));
  EXPECT_TRUE(footprints_overlap(a, diamond, 0.0145));
}

TEST(Footprint, OverlapAgreesWithTheExactGapOfRandomRectangles) {
  Rng rng(21);
  int separated = 0, close = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Footprint a{Vec2(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)), rng.uniform(-kPi, kPi),
                      Vec2(rng.uniform(0.01, 0.08), rng.uniform(0.005, 0.04))};
    const Footprint b{Vec2(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)), rng.uniform(-kPi, kPi),
                      Vec2(rng.uniform(0.01, 0.08), rng.uniform(0.005, 0.04))};
    const double margin = rng.uniform(0.0, 0.05);
    const double gap = footprint_gap(a, b);
    const bool overlap = footprints_overlap(a, b, margin);
    EXPECT_EQ(overlap, footprints_overlap(b, a, margin)) << "trial " << trial;
    // Closer than the margin: always an overlap. Apart by more: the test may be conservative (separating axes of
    // grown rectangles) but never when the gap is more than the margin times sqrt 2 along a diagonal.
    if (gap < margin) {
      EXPECT_TRUE(overlap) << "trial " << trial << ": gap " << gap << " < margin " << margin;
    }
    if (gap > margin * std::sqrt(2.0) + 1e-12) {
      EXPECT_FALSE(overlap) << "trial " << trial << ": gap " << gap;
    }
    separated += gap > margin;
    close += gap < margin;
  }
  EXPECT_GT(separated, 200);
  EXPECT_GT(close, 200);
}

TEST(Footprint, OnTheTableWithinTheMargin) {
  const Vec2 table(0.3, 0.4);
  const Footprint f{Vec2(0.17, 0.0), 0, Vec2(0.1, 0.05)};  // reaches x = 0.27
  EXPECT_TRUE(footprint_on_table(f, table, 0.02));
  EXPECT_TRUE(footprint_on_table(f, table, 0.0299));
  EXPECT_FALSE(footprint_on_table(f, table, 0.0301));
  const Footprint turned{Vec2(0.24, 0.0), kPi / 2, Vec2(0.1, 0.05)};  // now reaches x = 0.29
  EXPECT_TRUE(footprint_on_table(turned, table, 0.0));
  EXPECT_FALSE(footprint_on_table(turned, table, 0.02));
  const Footprint diagonal{Vec2(0.0, -0.3), kPi / 4, Vec2(0.05, 0.05)};  // reaches y = -0.3707
  EXPECT_TRUE(footprint_on_table(diagonal, table, 0.029));
  EXPECT_FALSE(footprint_on_table(diagonal, table, 0.03));
  EXPECT_FALSE(footprint_on_table({Vec2(-0.31, 0), 0, Vec2(0.01, 0.01)}, table, 0)) << "off the -x edge";
}

// --- place_footprints ---------------------------------------------------------------------------------------

std::vector<PlacementRequest> random_requests(Rng& rng, int n) {
  std::vector<PlacementRequest> out;
  for (int i = 0; i < n; ++i) out.push_back({Vec2(rng.uniform(0.02, 0.12), rng.uniform(0.01, 0.06)), std::nullopt});
  return out;
}

void expect_valid_layout(const std::vector<Footprint>& f, const std::vector<PlacementRequest>& requests,
                         const Vec2& table, double margin, const std::string& what) {
  ASSERT_EQ(f.size(), requests.size()) << what;
  for (size_t i = 0; i < f.size(); ++i) {
    EXPECT_EQ(f[i].half, requests[i].half) << what << ": request " << i << " keeps its size";
    const Vec2 r = reach(f[i]);
    EXPECT_LE(r.x(), table.x() - margin + 1e-12) << what << ": " << i << " within the table less the margin";
    EXPECT_LE(r.y(), table.y() - margin + 1e-12) << what << ": " << i;
    for (size_t j = i + 1; j < f.size(); ++j)
      EXPECT_GE(footprint_gap(f[i], f[j]), margin - 1e-12) << what << ": " << i << " and " << j << " too close";
  }
}

TEST(Placement, RandomLayoutsKeepTheMarginAndTheTable) {
  Rng sizes(5);
  const Vec2 table(0.35, 0.45);
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const std::vector<PlacementRequest> requests = random_requests(sizes, 8);
    const double margin = 0.01 + 0.002 * seed;
    Rng rng(seed);
    int failed = -1;
    const auto layout = place_footprints(requests, table, margin, rng, 300, 20, &failed);
    ASSERT_TRUE(layout.has_value()) << "seed " << seed << ": request " << failed;
    EXPECT_EQ(failed, -1) << "untouched on success";
    expect_valid_layout(*layout, requests, table, margin, "seed " + std::to_string(seed));
  }
}

TEST(Placement, ALayoutIsAFunctionOfTheSeed) {
  Rng sizes(6);
  const std::vector<PlacementRequest> requests = random_requests(sizes, 6);
  const Vec2 table(0.3, 0.4);
  Rng a(9), b(9), c(10);
  const auto la = place_footprints(requests, table, 0.02, a), lb = place_footprints(requests, table, 0.02, b),
             lc = place_footprints(requests, table, 0.02, c);
  ASSERT_TRUE(la && lb && lc);
  double moved = 0;
  for (size_t i = 0; i < requests.size(); ++i) {
    EXPECT_EQ((*la)[i].centre, (*lb)[i].centre);
    EXPECT_EQ((*la)[i].yaw, (*lb)[i].yaw);
    moved += ((*la)[i].centre - (*lc)[i].centre).norm();
  }
  EXPECT_EQ(a.state(), b.state());
  EXPECT_GT(moved, 0.05) << "another seed, another layout";
}

TEST(Placement, FixedRequestsStayWhereTheyAreAsked) {
  std::vector<PlacementRequest> requests = {{Vec2(0.1, 0.05), Vec3(0.1, -0.2, 0.7)},
                                            {Vec2(0.05, 0.03), std::nullopt},
                                            {Vec2(0.04, 0.04), Vec3(-0.15, 0.25, -2.0)},
                                            {Vec2(0.06, 0.02), std::nullopt},
                                            {Vec2(0.03, 0.03), std::nullopt}};
  const Vec2 table(0.3, 0.4);
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    Rng rng(seed);
    const auto layout = place_footprints(requests, table, 0.02, rng);
    ASSERT_TRUE(layout.has_value());
    EXPECT_EQ((*layout)[0].centre, Vec2(0.1, -0.2));
    EXPECT_EQ((*layout)[0].yaw, 0.7);
    EXPECT_EQ((*layout)[2].centre, Vec2(-0.15, 0.25));
    EXPECT_EQ((*layout)[2].yaw, -2.0);
    expect_valid_layout(*layout, requests, table, 0.02, "seed " + std::to_string(seed));
  }
}

TEST(Placement, FailuresNameTheRequest) {
  const Vec2 table(0.3, 0.4);
  Rng rng(1);
  int failed = -1;
  // Too big for the table at any yaw.
  const std::vector<PlacementRequest> huge = {{Vec2(0.05, 0.05), std::nullopt}, {Vec2(0.5, 0.5), std::nullopt}};
  EXPECT_FALSE(place_footprints(huge, table, 0.02, rng, 50, 3, &failed));
  EXPECT_EQ(failed, 1);
  // Two fixed at one place: the later one is named.
  failed = -1;
  const std::vector<PlacementRequest> clash = {{Vec2(0.05, 0.05), Vec3(0, 0, 0)},
                                               {Vec2(0.05, 0.05), std::nullopt},
                                               {Vec2(0.05, 0.05), Vec3(0.09, 0, 0)}};
  EXPECT_FALSE(place_footprints(clash, table, 0.02, rng, 50, 3, &failed));
  EXPECT_EQ(failed, 2) << "8 cm apart is closer than two 5 cm half sizes and the margin";
  // A fixed one off the table.
  failed = -1;
  const std::vector<PlacementRequest> off = {{Vec2(0.05, 0.05), Vec3(0.28, 0, 0)}};
  EXPECT_FALSE(place_footprints(off, table, 0.02, rng, 50, 3, &failed));
  EXPECT_EQ(failed, 0);
  // More than fits: 30 plates of 16 x 16 cm on a 60 x 80 cm table.
  failed = -1;
  std::vector<PlacementRequest> crowd(30, {Vec2(0.08, 0.08), std::nullopt});
  EXPECT_FALSE(place_footprints(crowd, table, 0.02, rng, 30, 2, &failed));
  EXPECT_GE(failed, 0);
  EXPECT_LT(failed, 30);
}

// --- table-top scenes ---------------------------------------------------------------------------------------

TabletopSpec spec_of(std::vector<std::string> objects, std::vector<std::string> props) {
  TabletopSpec spec;
  for (auto& o : objects) spec.objects.push_back({o, std::nullopt});
  for (auto& p : props) spec.props.push_back({p, std::nullopt});
  return spec;
}

struct Placed {
  std::string name;
  const ToolModel* model;
  Pose pose;
};

std::vector<Placed> placed_items(const TabletopScene& scene) {
  std::vector<Placed> out;
  for (const TabletopObject& o : scene.objects) out.push_back({o.name, &o.model, o.world_from_object});
  for (const TabletopProp& p : scene.props) out.push_back({p.name, &p.prop.model, p.world_from_prop});
  return out;
}

// The reach of a placed model's own geometry along a world direction.
double world_support(const Placed& p, const Vec3& direction) {
  return tool_support(*p.model, p.pose.linear().transpose() * direction) + p.pose.translation().dot(direction);
}

// Checked on the models' geometry through their support functions: every object rests on the table top, within
// the table less the margin, and for every pair one of their footprints' axes separates their geometry by at
// least the margin.
void expect_valid_tabletop(const TabletopScene& scene, double margin, const std::string& what) {
  const std::vector<Placed> items = placed_items(scene);
  for (size_t i = 0; i < items.size(); ++i) {
    const Placed& a = items[i];
    EXPECT_NEAR(world_support(a, -Vec3::UnitZ()), 0, 1e-9) << what << " " << a.name << ": resting on z = 0";
    EXPECT_NEAR(a.pose.linear().col(2).z(), 1, 1e-12) << what << " " << a.name << ": upright, turned about z only";
    for (const Vec3& d : std::vector<Vec3>{Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY()})
      EXPECT_LE(world_support(a, d), scene.table_half_size.dot(d.head<2>().cwiseAbs()) - margin + 1e-9)
          << what << " " << a.name << " leaves the table along " << d.transpose();
    for (size_t j = i + 1; j < items.size(); ++j) {
      const Placed& b = items[j];
      double best = -1e9;
      for (const Placed* f : {&a, &b})
        for (int k = 0; k < 2; ++k) {
          const Vec3 n = f->pose.linear().col(k);
          best = std::max({best, -world_support(b, -n) - world_support(a, n), -world_support(a, -n) - world_support(b, n)});
        }
      EXPECT_GE(best, margin - 1e-9) << what << ": " << a.name << " and " << b.name << " are closer than the margin";
    }
  }
}

TEST(Tabletop, ObjectsKeepTheMarginOnTheirOwnGeometry) {
  for (uint64_t seed = 11; seed <= 18; ++seed) {
    TabletopSpec spec = spec_of({"knife"}, {"peg", "string", "beans"});
    spec.random_objects = 5;
    spec.random_unseen = seed % 2 == 1;
    spec.margin_m = 0.015 + 0.005 * (seed % 3);
    const TabletopScene scene = make_tabletop(spec, seed);
    ASSERT_EQ(scene.objects.size(), 6u);
    ASSERT_EQ(scene.props.size(), 3u);
    expect_valid_tabletop(scene, spec.margin_m, "seed " + std::to_string(seed));
  }
}

TEST(Tabletop, RandomObjectsAreDrawnWithoutRepeatsWhileTheListLasts) {
  TabletopSpec spec;
  spec.table_half_size = Vec2(1.0, 1.0);
  spec.random_objects = 17;
  const TabletopScene umd = make_tabletop(spec, 3);
  std::set<std::string> categories;
  for (const TabletopObject& o : umd.objects) {
    categories.insert(o.category);
    EXPECT_FALSE(o.unseen) << o.name;
  }
  EXPECT_EQ(categories.size(), 17u) << "every UMD category once";
  spec.random_objects = 13;
  spec.random_unseen = true;
  const TabletopScene unseen = make_tabletop(spec, 4);
  std::map<std::string, int> counts;
  for (const TabletopObject& o : unseen.objects) {
    ++counts[o.category];
    EXPECT_TRUE(o.unseen) << o.name;
    EXPECT_TRUE(is_unseen_object(o.category)) << o.name;
  }
  EXPECT_EQ(counts.size(), 10u) << "every unseen object before any repeats";
  for (const auto& [name, n] : counts) EXPECT_LE(n, 2) << name;
  expect_valid_tabletop(unseen, spec.margin_m, "13 unseen objects");
}

TEST(Tabletop, NamesAndInstancesCountObjectsThenProps) {
  TabletopSpec spec = spec_of({"knife", "mug", "knife", "can"}, {"peg", "beans", "peg"});
  const TabletopScene scene = make_tabletop(spec, 5);
  ASSERT_EQ(scene.objects.size(), 4u);
  ASSERT_EQ(scene.props.size(), 3u);
  const std::vector<std::string> objects = {"knife_1", "mug_1", "knife_2", "can_1"};
  const std::vector<std::string> props = {"peg_1", "beans_1", "peg_2"};
  for (size_t i = 0; i < objects.size(); ++i) {
    EXPECT_EQ(scene.objects[i].name, objects[i]);
    EXPECT_EQ(scene.objects[i].instance, static_cast<int>(i) + 1);
    EXPECT_EQ(scene.objects[i].category, spec.objects[i].name);
    EXPECT_EQ(scene.objects[i].model.category, spec.objects[i].name);
  }
  EXPECT_TRUE(scene.objects[3].unseen);
  EXPECT_FALSE(scene.objects[0].unseen);
  for (size_t i = 0; i < props.size(); ++i) {
    EXPECT_EQ(scene.props[i].name, props[i]);
    EXPECT_EQ(scene.props[i].instance, 5 + static_cast<int>(i));
    EXPECT_EQ(scene.props[i].prop.kind, spec.props[i].name);
  }
  EXPECT_NE(scene.objects[0].model.mass, scene.objects[2].model.mass) << "two knives, two instances";
  EXPECT_EQ(scene.seed, 5u);
  EXPECT_EQ(scene.table_half_size, spec.table_half_size);
}

TEST(Tabletop, FixedPosesAreKeptWithTheirYaw) {
  TabletopSpec spec = spec_of({"hammer", "cup", "spoon"}, {"string"});
  spec.objects[0].pose = Vec3(-0.1, 0.2, 1.0);
  spec.props[0].pose = Vec3(0.1, -0.2, -0.5);
  const TabletopScene scene = make_tabletop(spec, 8);
  const Pose& hammer = scene.objects[0].world_from_object;
  EXPECT_LT((hammer.translation() - Vec3(-0.1, 0.2, 0)).norm(), 1e-12);
  EXPECT_NEAR(std::atan2(hammer.linear()(1, 0), hammer.linear()(0, 0)), 1.0, 1e-12);
  const Pose& string = scene.props[0].world_from_prop;
  EXPECT_LT((string.translation() - Vec3(0.1, -0.2, 0)).norm(), 1e-12);
  EXPECT_NEAR(std::atan2(string.linear()(1, 0), string.linear()(0, 0)), -0.5, 1e-12);
  EXPECT_LT((scene.props[0].target_world - string * scene.props[0].prop.target).norm(), 1e-12);
  expect_valid_tabletop(scene, 0.0, "fixed poses");  // the margin to the edge is not asked of fixed poses
}

TEST(Tabletop, TheSameModelsWhateverTheLighting) {
  // Separate random streams: the models and their places do not depend on the room or the lights.
  TabletopSpec spec = spec_of({"scoop", "jar"}, {"beans"});
  spec.random_objects = 2;
  TabletopSpec flat = spec;
  flat.random_lighting = false;
  flat.textures = false;
  const TabletopScene a = make_tabletop(spec, 13), b = make_tabletop(flat, 13);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].category, b.objects[i].category);
    EXPECT_EQ(a.objects[i].model.mass, b.objects[i].model.mass);
    EXPECT_TRUE(a.objects[i].world_from_object.isApprox(b.objects[i].world_from_object, 0));
  }
  EXPECT_EQ(a.props[0].target_world, b.props[0].target_world);
  EXPECT_NE(a.capture.light.position, b.capture.light.position) << "the lighting itself differs";
}

TEST(Tabletop, RoomAndLights) {
  TabletopSpec spec = spec_of({"knife"}, {});
  spec.random_lighting = false;
  spec.textures = false;
  spec.depth_noise = false;
  const TabletopScene scene = make_tabletop(spec, 2);
  std::map<std::string, const Solid*> solids;
  for (const Solid& s : scene.solids) solids[s.name] = &s;
  ASSERT_EQ(solids.size(), 3u);
  const Solid& table = *solids.at("table");
  EXPECT_EQ(table.kind, Solid::Kind::kBox);
  EXPECT_NEAR(table.pose.translation().z() + table.half_extents.z(), 0, 1e-12) << "the table top at z = 0";
  EXPECT_NEAR(table.half_extents.x(), spec.table_half_size.x() + 0.1, 1e-12) << "10 cm beyond the resting area";
  EXPECT_NEAR(table.half_extents.y(), spec.table_half_size.y() + 0.1, 1e-12);
  EXPECT_LT(solids.at("floor")->pose.translation().z(), -0.69);
  // The wall faces the camera, beyond the table.
  const Solid& wall = *solids.at("wall");
  const Vec3 normal = wall.pose.linear().col(2), eye = scene.world_from_camera.translation();
  EXPECT_GT(normal.dot(eye - wall.pose.translation()), 0) << "facing the camera";
  EXPECT_GT((wall.pose.translation()).head<2>().norm(), spec.table_half_size.norm());
  EXPECT_FALSE(scene.capture.depth_noise);
  EXPECT_LT((scene.capture.light.position - (eye + Vec3(0, 0, 0.6))).norm(), 1e-12) << "the fixed lamp";
  for (const Solid& s : scene.solids) EXPECT_EQ(s.top.texture, Texture::kPlain) << s.name;
}

TEST(Tabletop, RefusesBadSpecs) {
  TabletopSpec spec = spec_of({"knife"}, {});
  spec.table_half_size = Vec2(0.3, 0.0);
  EXPECT_THROW(make_tabletop(spec, 1), std::invalid_argument);
  spec = spec_of({"knife"}, {});
  spec.random_objects = -1;
  EXPECT_THROW(make_tabletop(spec, 1), std::invalid_argument);
  spec = spec_of({"knife", "mug"}, {});
  spec.objects[1].pose = Vec3(0.29, 0.0, 0.0);  // half of the mug over the edge
  try {
    make_tabletop(spec, 1);
    ADD_FAILURE() << "a fixed pose off the table must throw";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("mug_1"), std::string::npos) << what;
    EXPECT_NE(what.find("fixed pose"), std::string::npos) << what;
  }
  spec = spec_of({}, {"peg", "anvil"});
  try {
    make_tabletop(spec, 1);
    ADD_FAILURE() << "an unknown prop must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("anvil"), std::string::npos) << e.what();
  }
}

TEST(Tabletop, ObjectNames) {
  for (const std::string& c : tool_categories()) EXPECT_TRUE(is_tabletop_object(c)) << c;
  for (const std::string& n : unseen_object_names()) EXPECT_TRUE(is_tabletop_object(n)) << n;
  for (const std::string& p : prop_kinds()) EXPECT_FALSE(is_tabletop_object(p)) << p << " is a prop";
  EXPECT_FALSE(is_tabletop_object("teapot"));
  EXPECT_FALSE(is_tabletop_object(""));
}

TEST(TabletopCamera, PoseFromItsParameters) {
  TabletopCamera camera;
  camera.elevation_deg = 50;
  camera.azimuth_deg = 90;
  camera.distance_m = 0.75;
  camera.look_at = Vec3(0.1, 0, 0);
  const Pose p = camera.pose();
  const Vec3 eye = p.translation();
  EXPECT_LT((eye - (Vec3(0.1, 0, 0) + 0.75 * Vec3(0, std::cos(50 * kPi / 180), std::sin(50 * kPi / 180)))).norm(), 1e-12)
      << "at azimuth 90 the camera is on +y";
  EXPECT_LT((p.linear().col(2) - (camera.look_at - eye).normalized()).norm(), 1e-12) << "looking at look_at";
  EXPECT_TRUE((p.linear().transpose() * p.linear()).isIdentity(1e-12));
  EXPECT_NEAR(p.linear().determinant(), 1, 1e-12) << "a right-handed camera frame";
  camera.roll_deg = 90;
  const Pose rolled = camera.pose();
  EXPECT_LT((rolled.linear().col(0) - p.linear().col(1)).norm(), 1e-12) << "rolled 90: image x is the old image y";
  EXPECT_LT((rolled.translation() - eye).norm(), 1e-12);
  Pose fixed = Pose::Identity();
  fixed.translation() = Vec3(1, 2, 3);
  camera.world_from_camera = fixed;
  EXPECT_TRUE(camera.pose().isApprox(fixed, 0)) << "world_from_camera replaces the five parameters";
}

}  // namespace
}  // namespace affctx::sim
