// The primitives of sim/shape.h against closed forms: the sign and the value of each kind's signed distance at
// points whose distance is known (exact where the header says exact, a lower bound elsewhere), the gradient as
// the outward normal, the support function, and the convenience constructors' clamps and refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/random.h"
#include "sim/shape.h"

namespace affctx::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Points on the surface: random points in a cube of half side `reach` pulled onto it along the gradient.
std::vector<Vec3> surface_points(const Shape& s, Rng& rng, int n, double reach) {
  std::vector<Vec3> points;
  for (int i = 0; i < n; ++i) {
    Vec3 p(rng.uniform(-reach, reach), rng.uniform(-reach, reach), rng.uniform(-reach, reach));
    for (int it = 0; it < 40 && std::abs(sdf(s, p)) > 1e-10; ++it) p -= sdf(s, p) * sdf_gradient(s, p).normalized();
    if (std::abs(sdf(s, p)) < 1e-8) points.push_back(p);
  }
  return points;
}

double nearest(const std::vector<Vec3>& points, const Vec3& p) {
  double best = 1e9;
  for (const Vec3& q : points) best = std::min(best, (q - p).norm());
  return best;
}

// --- kRoundCone ---------------------------------------------------------------------------------------------

TEST(ShapeSdf, RoundConeAtKnownPoints) {
  // Radii 2 cm at a (the origin) and 1 cm at b, 10 cm along x.
  const Shape s = round_cone(Vec3::Zero(), Vec3(0.1, 0, 0), 0.02, 0.01);
  EXPECT_NEAR(sdf(s, Vec3::Zero()), -0.02, 1e-12) << "the centre of the large end sphere";
  EXPECT_NEAR(sdf(s, Vec3(0.1, 0, 0)), -0.01, 1e-12) << "the centre of the small end sphere";
  EXPECT_NEAR(sdf(s, Vec3(-0.05, 0, 0)), 0.03, 1e-12) << "on the axis behind a";
  EXPECT_NEAR(sdf(s, Vec3(0.15, 0, 0)), 0.04, 1e-12) << "on the axis beyond b";
  EXPECT_NEAR(sdf(s, Vec3(-0.02, 0, 0)), 0, 1e-12) << "the tip of the large end";
  EXPECT_NEAR(sdf(s, Vec3(0.11, 0, 0)), 0, 1e-12) << "the tip of the small end";
  // Beside the side: the side line is tangent to both circles, its normal (sin a, cos a), sin a = (ra - rb) / L.
  const double sin_a = 0.1, cos_a = std::sqrt(1 - sin_a * sin_a);
  for (const Vec3& p : {Vec3(0.05, 0.05, 0), Vec3(0.04, 0, -0.03), Vec3(0.06, 0.012, 0.012)}) {
    const double radial = std::hypot(p.y(), p.z());
    EXPECT_NEAR(sdf(s, p), p.x() * sin_a + radial * cos_a - 0.02, 1e-12) << p.transpose();
  }
  // Inside, on the side's normal through the axis: the tangent line is the nearest surface.
  const Vec3 inner(0.05, 0.005, 0);
  EXPECT_LT(sdf(s, inner), 0);
  EXPECT_NEAR(sdf(s, inner), inner.x() * sin_a + inner.y() * cos_a - 0.02, 1e-12);
}

TEST(ShapeSdf, RoundConeOutsideIsTheDistanceToItsInterpolatedSpheres) {
  // The hull of two balls is the union of the balls interpolated between them, and the distance of an outside
  // point to a union is the least distance to its members.
  const Vec3 a(-0.03, 0.01, 0.0), b(0.05, -0.02, 0.015);
  const double ra = 0.006, rb = 0.015;
  const Shape s = round_cone(a, b, ra, rb);
  Rng rng(11);
  int outside = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec3 p(rng.uniform(-0.08, 0.1), rng.uniform(-0.07, 0.06), rng.uniform(-0.05, 0.06));
    // |p - c(t)| - r(t) is convex in t: a ternary search finds its least value.
    const auto f = [&](double t) { return (p - (a + t * (b - a))).norm() - (ra + t * (rb - ra)); };
    double lo = 0, hi = 1;
    for (int it = 0; it < 200; ++it) {
      const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
      if (f(m1) < f(m2)) hi = m2; else lo = m1;
    }
    const double best = std::min({f(0), f(1), f((lo + hi) / 2)});
    if (best <= 0) {
      EXPECT_LE(sdf(s, p), 1e-9) << "inside a member ball, inside the hull: " << p.transpose();
      continue;
    }
    ++outside;
    EXPECT_NEAR(sdf(s, p), best, 1e-10) << p.transpose();
  }
  EXPECT_GT(outside, 200);
}

// --- kCylinder ----------------------------------------------------------------------------------------------

TEST(ShapeSdf, CylinderAtKnownPoints) {
  const Shape s = cylinder(0.03, 0.02);
  EXPECT_NEAR(sdf(s, Vec3::Zero()), -0.02, 1e-12) << "the nearer face is a cap";
  EXPECT_NEAR(sdf(s, Vec3(0.025, 0, 0)), -0.005, 1e-12);
  EXPECT_NEAR(sdf(s, Vec3(0, 0.03, 0.01)), 0, 1e-12) << "on the side";
  EXPECT_NEAR(sdf(s, Vec3(0.01, 0.01, -0.02)), 0, 1e-12) << "on the bottom cap";
  EXPECT_NEAR(sdf(s, Vec3(0.05, 0, 0.005)), 0.02, 1e-12);
  EXPECT_NEAR(sdf(s, Vec3(0, 0, 0.05)), 0.03, 1e-12);
  EXPECT_NEAR(sdf(s, Vec3(0.036, 0.048, 0.06)), std::hypot(0.03, 0.04), 1e-12) << "beyond the rim";
  // Random points against the closed form of a finite cylinder.
  Rng rng(2);
  for (int i = 0; i < 300; ++i) {
    const Vec3 p(rng.uniform(-0.06, 0.06), rng.uniform(-0.06, 0.06), rng.uniform(-0.05, 0.05));
    const double dr = std::hypot(p.x(), p.y()) - 0.03, dz = std::abs(p.z()) - 0.02;
    const double expected = dr <= 0 && dz <= 0 ? std::max(dr, dz) : std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
    EXPECT_NEAR(sdf(s, p), expected, 1e-12) << p.transpose();
  }
}

TEST(ShapeSdf, RoundedCylinderKeepsItsSizeAndRoundsItsRims) {
  const double r = 0.005;
  const Shape s = cylinder(0.03, 0.02, r);
  EXPECT_NEAR(sdf(s, Vec3(0, 0, 0.02)), 0, 1e-12) << "the cap's centre stays at the half height";
  EXPECT_NEAR(sdf(s, Vec3(0.03, 0, 0)), 0, 1e-12) << "the side stays at the radius";
  EXPECT_NEAR(sdf(s, Vec3(0.03, 0, 0.02)), (std::sqrt(2.0) - 1) * r, 1e-12) << "the sharp rim is cut off";
  EXPECT_NEAR(sdf(s, Vec3(0.025 + r / std::sqrt(2.0), 0, 0.015 + r / std::sqrt(2.0))), 0, 1e-12) << "on the round";
}

// --- kBox ---------------------------------------------------------------------------------------------------

TEST(ShapeSdf, BoxIsTheExactDistance) {
  const Vec3 h(0.04, 0.02, 0.01);
  const Shape s = box(h);
  EXPECT_NEAR(sdf(s, Vec3::Zero()), -0.01, 1e-12);
  EXPECT_NEAR(sdf(s, Vec3(0.04, 0.0, 0.0)), 0, 1e-12);
  EXPECT_NEAR(sdf(s, Vec3(0.04, 0.02, 0.01)), 0, 1e-12) << "a corner";
  EXPECT_NEAR(sdf(s, Vec3(0.07, 0.06, 0.01)), 0.05, 1e-12) << "beyond an edge: 3-4-5";
  Rng rng(3);
  for (int i = 0; i < 400; ++i) {
    const Vec3 p(rng.uniform(-0.08, 0.08), rng.uniform(-0.05, 0.05), rng.uniform(-0.04, 0.04));
    const Vec3 clamped = p.cwiseMax(-h).cwiseMin(h);
    const bool inside = (p.cwiseAbs() - h).maxCoeff() < 0;
    const double expected = inside ? -(h - p.cwiseAbs()).minCoeff() : (p - clamped).norm();
    EXPECT_NEAR(sdf(s, p), expected, 1e-12) << p.transpose();
  }
}

TEST(ShapeSdf, RoundedBoxIsTheShrunkBoxGrownByTheRounding) {
  const Vec3 h(0.04, 0.02, 0.01);
  const double r = 0.003;
  const Shape s = box(h, r), core = box(h - Vec3::Constant(r));
  EXPECT_NEAR(sdf(s, Vec3(0.04, 0, 0)), 0, 1e-12) << "the faces stay at the half extents";
  EXPECT_NEAR(sdf(s, h), (std::sqrt(3.0) - 1) * r, 1e-12) << "the corner is rounded off";
  Rng rng(4);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(rng.uniform(-0.06, 0.06), rng.uniform(-0.04, 0.04), rng.uniform(-0.03, 0.03));
    EXPECT_NEAR(sdf(s, p), sdf(core, p) - r, 1e-12);
  }
}

// --- kPrism -------------------------------------------------------------------------------------------------

TEST(ShapeSdf, FlatPrismOfARectangleIsABox) {
  const Shape plate = prism({{-0.04, -0.02}, {0.04, -0.02}, {0.04, 0.02}, {-0.04, 0.02}}, 0.01);
  const Shape block = box(Vec3(0.04, 0.02, 0.005));
  Rng rng(5);
  for (int i = 0; i < 400; ++i) {
    const Vec3 p(rng.uniform(-0.07, 0.07), rng.uniform(-0.05, 0.05), rng.uniform(-0.03, 0.03));
    EXPECT_NEAR(sdf(plate, p), sdf(block, p), 1e-12) << p.transpose();
  }
}

TEST(ShapeSdf, PrismDistanceDoesNotDependOnTheWinding) {
  // sim/tool_model.cpp's knife and saw outlines run clockwise: the distance must not care.
  std::vector<Vec2> ccw = {{0, -0.01}, {0.08, -0.012}, {0.1, 0}, {0.06, 0.015}, {0, 0.01}};
  std::vector<Vec2> cw(ccw.rbegin(), ccw.rend());
  const Shape a = prism(ccw, 0.002), b = prism(cw, 0.002);
  Rng rng(6);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(rng.uniform(-0.02, 0.12), rng.uniform(-0.03, 0.03), rng.uniform(-0.01, 0.01));
    EXPECT_NEAR(sdf(a, p), sdf(b, p), 1e-15);
  }
  EXPECT_LT(sdf(a, Vec3(0.05, 0, 0)), 0);
  EXPECT_NEAR(sdf(a, Vec3(0.05, 0, 0)), -0.001, 1e-12) << "deep in the outline: half the thickness";
}

TEST(ShapeSdf, HolesAreCutThroughAPrism) {
  // A 10 x 6 cm plate, 4 mm thick, with a 2 x 2 cm square hole in its middle.
  const std::vector<Vec2> hole = {{-0.01, -0.01}, {0.01, -0.01}, {0.01, 0.01}, {-0.01, 0.01}};
  const Shape s = prism({{-0.05, -0.03}, {0.05, -0.03}, {0.05, 0.03}, {-0.05, 0.03}}, 0.004, 0, {hole});
  EXPECT_NEAR(sdf(s, Vec3::Zero()), 0.01, 1e-12) << "the hole's centre: 1 cm from its walls";
  EXPECT_NEAR(sdf(s, Vec3(0.01, 0.0, 0.0)), 0, 1e-12) << "on the hole's wall";
  EXPECT_NEAR(sdf(s, Vec3(0.03, 0.0, 0.0)), -0.002, 1e-12) << "in the material: half the thickness";
  EXPECT_NEAR(sdf(s, Vec3(0.03, 0.0, 0.01)), 0.008, 1e-12) << "above the material";
  EXPECT_GT(sdf(s, Vec3(0, 0, 0.001)), 0) << "within the plate's thickness but in the hole";
}

TEST(ShapeSdf, BentPrismCurlsUpAboutTheXAxis) {
  // A strip 10 cm along x, 6 cm across, 2 mm thick, bent about the line y = 0, z = R.
  const double R = 0.05, t = 0.002;
  const Shape s = prism({{0, -0.03}, {0.1, -0.03}, {0.1, 0.03}, {0, 0.03}}, t, R);
  EXPECT_NEAR(sdf(s, Vec3(0.05, 0, 0)), -t / 2, 1e-12) << "the bottom of the bend is flat";
  for (double across : {-0.02, 0.01, 0.02}) {
    const double angle = across / R;
    const Vec3 mid(0.05, R * std::sin(angle), R - R * std::cos(angle));  // on the bent mid-surface
    EXPECT_NEAR(sdf(s, mid), -t / 2, 1e-12) << "across " << across;
    const Vec3 outward = Vec3(0, -std::sin(angle), std::cos(angle)) * -1;  // away from the bend's centre
    EXPECT_NEAR(sdf(s, mid + outward * (t / 2)), 0, 1e-12) << "the outer face";
    EXPECT_NEAR(sdf(s, mid + outward * 0.005), 0.005 - t / 2, 1e-12) << "off the outer face along its normal";
  }
  // Where the unbent strip would be, the bent one has curled away.
  EXPECT_GT(sdf(s, Vec3(0.05, 0.028, 0)), 0.001);
}

// --- kShell -------------------------------------------------------------------------------------------------

TEST(ShapeSdf, HemisphericalShellAtKnownPoints) {
  // Radius 4 cm, a 4 mm wall centred on that sphere, cut at z = 0 (the lower half kept).
  const double r = 0.04, wall = 0.004, t = wall / 2;
  const Shape s = shell(r, wall, 0.0);
  EXPECT_NEAR(sdf(s, Vec3(0, 0, -r)), -t, 1e-12) << "the middle of the wall at the bottom";
  EXPECT_NEAR(sdf(s, Vec3(0, 0, -r - t)), 0, 1e-12) << "the outside of the bottom";
  EXPECT_NEAR(sdf(s, Vec3(0, 0, -r + t)), 0, 1e-12) << "the inside of the bottom";
  EXPECT_NEAR(sdf(s, Vec3(0, 0, -0.05)), 0.05 - r - t, 1e-12) << "below it";
  EXPECT_NEAR(sdf(s, Vec3::Zero()), r - t, 1e-12) << "hollow: the centre is a wall's inner radius away";
  EXPECT_NEAR(sdf(s, Vec3(0, 0, 0.03)), std::hypot(r, 0.03) - t, 1e-12) << "above the cut: the rim is nearest";
  EXPECT_NEAR(sdf(s, Vec3(r, 0, 0)), -t, 1e-12) << "the rim's middle";
  EXPECT_NEAR(sdf(s, Vec3(r, 0, t)), 0, 1e-12) << "the rim is rounded by half the wall";
  const Vec3 side = Vec3(1, 1, -1).normalized();
  EXPECT_NEAR(sdf(s, side * (r + 0.01)), 0.01 - t, 1e-12) << "radially off the kept half";
  EXPECT_NEAR(sdf(s, -side * (r + 0.01)), std::hypot((r + 0.01) * std::sqrt(2.0 / 3) - r, (r + 0.01) / std::sqrt(3.0)) - t,
              1e-12)
      << "radially off the cut-away half: the rim is nearest";
}

TEST(ShapeSdf, ScaledShellIsALowerBoundWithTheRightSign) {
  const double r = 0.04, wall = 0.004, t = wall / 2;
  const Shape s = shell(r, wall, 0.5 * r, Vec3(2, 1, 1));
  EXPECT_LT(sdf(s, Vec3(2 * r, 0, 0)), 0) << "in the wall at the end of the long axis";
  EXPECT_LT(sdf(s, Vec3(0, 0, -r)), 0) << "in the wall at the bottom";
  EXPECT_GT(sdf(s, Vec3::Zero()), 0) << "hollow";
  // 1.6 cm beyond the long axis' outer surface (at 2 (r + t)): at most that far, and outside.
  const double d = sdf(s, Vec3(2 * (r + t) + 0.016, 0, 0));
  EXPECT_GT(d, 0);
  EXPECT_LE(d, 0.016 + 1e-12);
  EXPECT_NEAR(sdf(s, Vec3(0, 0, -r - t - 0.01)), 0.01, 1e-12) << "along the unscaled axis it is exact";
}

// --- kContainer ---------------------------------------------------------------------------------------------

TEST(ShapeSdf, ContainerAtKnownPoints) {
  // A cup: 3 cm radius at the bottom, 4 cm at the top, 9 cm high, a 4 mm wall and a 6 mm floor.
  const double rb = 0.03, rt = 0.04, h = 0.09, wall = 0.004, floor = 0.006;
  const Shape s = container(rb, rt, h, wall, floor);
  const auto outer = [&](double z) { return rb + (rt - rb) * z / h; };
  const double cos_slope = std::cos(std::atan((rt - rb) / h));
  EXPECT_NEAR(sdf(s, Vec3(0, 0, -0.01)), 0.01, 1e-12) << "below the floor's middle";
  EXPECT_NEAR(sdf(s, Vec3(0, 0, floor / 2)), -floor / 2, 1e-12) << "in the floor";
  EXPECT_NEAR(sdf(s, Vec3(0, 0, floor)), 0, 1e-12) << "on the floor's top";
  EXPECT_NEAR(sdf(s, Vec3(0.005, 0, 0)), 0, 1e-12) << "on the bottom";
  EXPECT_NEAR(sdf(s, Vec3(outer(h) - wall / 2, 0, h)), 0, 1e-12) << "on the rim";
  // In the wall's middle, half the (horizontal) wall from either face.
  const double mid = sdf(s, Vec3(0, outer(0.05) - wall / 2, 0.05));
  EXPECT_NEAR(mid, -wall / 2 * cos_slope, 1e-9) << "in the wall";
  EXPECT_NEAR(sdf(s, Vec3(outer(0.05), 0, 0.05)), 0, 1e-12) << "on the outside of the wall";
  // The cavity is empty: its axis is as far from the wall as the inner radius (across the slope) allows.
  const double inside = sdf(s, Vec3(0, 0, 0.05));
  EXPECT_GT(inside, 0) << "the cavity is not solid";
  EXPECT_LE(inside, (outer(0.05) - wall) + 1e-12) << "a lower bound of the distance to the inner wall";
  EXPECT_GT(inside, (outer(0.05) - wall) * cos_slope - 1e-9);
  EXPECT_GT(sdf(s, Vec3(0, 0, h + 0.02)), 0) << "open at the top";
  EXPECT_GT(sdf(s, Vec3(outer(0.05) + 0.01, 0, 0.05)), 0.009 * cos_slope) << "beside it";
}

TEST(ShapeSdf, ContainerTellsItsOutsideFromItsInside) {
  const double rb = 0.03, rt = 0.04, h = 0.09, wall = 0.004, floor = 0.006;
  const Shape s = container(rb, rt, h, wall, floor);
  const auto outer = [&](double z) { return rb + (rt - rb) * z / h; };
  EXPECT_TRUE(on_container_outside(s, Vec3(outer(0.05), 0, 0.05))) << "the outside of the wall";
  EXPECT_TRUE(on_container_outside(s, Vec3(0, -outer(0.02), 0.02))) << "low on the outside of the wall";
  EXPECT_TRUE(on_container_outside(s, Vec3(0.01, 0.01, 0))) << "the bottom";
  EXPECT_FALSE(on_container_outside(s, Vec3(outer(0.05) - wall, 0, 0.05))) << "the inside of the wall";
  EXPECT_FALSE(on_container_outside(s, Vec3(0.01, 0, floor))) << "the floor's top";
  EXPECT_FALSE(on_container_outside(s, Vec3(outer(h) - wall / 2, 0, h))) << "the rim";
}

// --- kTorusArc ----------------------------------------------------------------------------------------------

TEST(ShapeSdf, TorusRingAtKnownPoints) {
  const double major = 0.03, minor = 0.005;
  const Shape ring = torus_arc(major, minor, kPi);
  EXPECT_NEAR(sdf(ring, Vec3(0, major, 0)), -minor, 1e-8) << "on the tube's centre line";
  EXPECT_NEAR(sdf(ring, Vec3(-major, 0, 0)), -minor, 1e-8) << "all the way round";
  EXPECT_NEAR(sdf(ring, Vec3(0, -major, 0)), -minor, 1e-8);
  EXPECT_NEAR(sdf(ring, Vec3::Zero()), major - minor, 1e-12) << "the hole in the middle";
  EXPECT_NEAR(sdf(ring, Vec3(0, 0, 0.04)), std::hypot(major, 0.04) - minor, 1e-12) << "above the hole";
  EXPECT_NEAR(sdf(ring, Vec3(major + minor, 0, 0)), 0, 1e-12);
  Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.02, 0.02));
    EXPECT_NEAR(sdf(ring, p), std::hypot(std::hypot(p.x(), p.y()) - major, p.z()) - minor, 1e-10);
  }
}

TEST(ShapeSdf, TorusArcEndsAtItsAngleFromPlusY) {
  const double major = 0.03, minor = 0.005;
  const Shape half = torus_arc(major, minor, kPi / 2);  // the half with y >= 0, ends at (+-major, 0, 0)
  EXPECT_NEAR(sdf(half, Vec3(0, major, 0)), -minor, 1e-8) << "the middle of the arc, on +y";
  EXPECT_NEAR(sdf(half, Vec3(major, 0.0, 0)), -minor, 1e-8) << "an end";
  EXPECT_NEAR(sdf(half, Vec3(0, -major, 0)), std::sqrt(2.0) * major - minor, 1e-12)
      << "where the ring would be, the round ends are nearest";
  EXPECT_NEAR(sdf(half, Vec3(major, -0.02, 0)), 0.02 - minor, 1e-12) << "beyond an end, along the tube";
  const Shape arc = torus_arc(major, minor, kPi / 3);
  const Vec3 end(major * std::sin(kPi / 3), major * std::cos(kPi / 3), 0);
  EXPECT_NEAR(sdf(arc, end), -minor, 1e-8);
  EXPECT_GT(sdf(arc, Vec3(major * std::sin(kPi / 2), 0, 0)), 0) << "past the arc's end";
  EXPECT_LT(sdf(arc, Vec3(-major * std::sin(kPi / 6), major * std::cos(kPi / 6), 0)), 0) << "symmetric about y";
}

// --- every kind ---------------------------------------------------------------------------------------------

std::vector<Shape> one_of_each_kind() {
  return {round_cone(Vec3(-0.05, 0, 0), Vec3(0.05, 0, 0.01), 0.015, 0.008),
          cylinder(0.03, 0.02, 0.004),
          box(Vec3(0.04, 0.02, 0.01), 0.002),
          prism({{0, -0.01}, {0.08, -0.012}, {0.1, 0}, {0.06, 0.015}, {0, 0.01}}, 0.004),
          shell(0.03, 0.003, -0.01, Vec3(1.4, 1, 0.9)),
          container(0.03, 0.04, 0.09, 0.004, 0.006),
          torus_arc(0.03, 0.005, kPi * 0.6)};
}

TEST(ShapeSdf, TheGradientIsTheOutwardNormalOnEverySurface) {
  Rng rng(8);
  std::set<ShapeKind> kinds;
  for (const Shape& s : one_of_each_kind()) {
    kinds.insert(s.kind);
    const std::vector<Vec3> points = surface_points(s, rng, 400, 0.1);
    ASSERT_GT(points.size(), 100u) << shape_kind_name(s.kind);
    int checked = 0;
    for (const Vec3& p : points) {
      const Vec3 g = sdf_gradient(s, p);
      // Skip creases (a rim's edge, where a lower bound's pieces meet): the difference there is no gradient.
      if (g.norm() < 0.5 || g.norm() > 1.5) continue;
      ++checked;
      const Vec3 n = g.normalized();
      EXPECT_GT(sdf(s, p + 2e-4 * n), 5e-5) << shape_kind_name(s.kind) << ": outward at " << p.transpose();
      EXPECT_LT(sdf(s, p - 2e-4 * n), -5e-5) << shape_kind_name(s.kind) << ": inward at " << p.transpose();
    }
    EXPECT_GT(checked, static_cast<int>(points.size()) / 2) << shape_kind_name(s.kind);
  }
  EXPECT_EQ(kinds.size(), 7u);
  // Known normals.
  EXPECT_LT((sdf_gradient(box(Vec3(0.04, 0.02, 0.01)), Vec3(0.04, 0.005, 0.002)) - Vec3::UnitX()).norm(), 1e-6);
  EXPECT_LT((sdf_gradient(cylinder(0.03, 0.02), Vec3(0, 0, -0.02)) + Vec3::UnitZ()).norm(), 1e-6);
  const Vec3 radial = Vec3(0, 1, 1).normalized();
  EXPECT_LT((sdf_gradient(capsule(Vec3(-0.05, 0, 0), Vec3(0.05, 0, 0), 0.01), radial * 0.01) - radial).norm(), 1e-6);
}

// Lower-bound kinds: |sdf| never exceeds the distance to the (sampled) surface, and the sign is right.
void expect_lower_bound(const std::vector<Shape>& bounded, uint64_t seed) {
  Rng rng(seed);
  for (const Shape& s : bounded) {
    const std::vector<Vec3> surface = surface_points(s, rng, 6000, 0.15);
    ASSERT_GT(surface.size(), 2000u) << shape_kind_name(s.kind);
    int positive = 0, negative = 0;
    for (int i = 0; i < 300; ++i) {
      // Two thirds within 1.5 cm of the surface (inside and out), the rest anywhere around the shape.
      const Vec3 p = i % 3 ? Vec3(surface[rng.uniform_int(0, surface.size() - 1)] +
                                  0.015 * rng.uniform() * Vec3(rng.normal(), rng.normal(), rng.normal()).normalized())
                           : Vec3(rng.uniform(-0.08, 0.15), rng.uniform(-0.06, 0.06), rng.uniform(-0.05, 0.12));
      // The sampled surface's nearest point is at least as far as the true nearest point.
      const double d = sdf(s, p), sampled_distance = nearest(surface, p);
      EXPECT_LE(std::abs(d), sampled_distance + 1e-9) << shape_kind_name(s.kind) << " at " << p.transpose();
      positive += d > 0;
      negative += d < 0;
    }
    EXPECT_GT(positive, 50) << shape_kind_name(s.kind);
    EXPECT_GT(negative, 10) << shape_kind_name(s.kind) << ": points just inside the material";
  }
}

TEST(ShapeSdf, LowerBoundsNeverExceedTheDistanceToTheSurface) {
  expect_lower_bound({shell(0.03, 0.003, -0.01, Vec3(1.4, 1, 0.9)), container(0.03, 0.04, 0.09, 0.004, 0.006),
                      container(0.05, 0.02, 0.1, 0.003, 0.004),
                      prism({{-0.05, -0.03}, {0.05, -0.03}, {0.05, 0.03}, {-0.05, 0.03}}, 0.004, 0,
                            {{{-0.02, -0.01}, {0.0, -0.01}, {0.0, 0.01}, {-0.02, 0.01}},
                             {{0.01, 0.0}, {0.03, -0.01}, {0.03, 0.01}}})},
                     9);
}

// --- support ------------------------------------------------------------------------------------------------

TEST(ShapeSupport, ConvexKindsMatchTheirClosedForms) {
  Rng rng(10);
  const Vec3 h(0.04, 0.02, 0.01);
  const Shape block = box(h), rounded = box(h, 0.003), can = cylinder(0.03, 0.02), rounded_can = cylinder(0.03, 0.02, 0.005);
  const Vec3 a(-0.05, 0.01, 0), b(0.04, -0.02, 0.01);
  const Shape cone = round_cone(a, b, 0.015, 0.008);
  const std::vector<Vec2> outline = {{0, -0.01}, {0.08, -0.012}, {0.1, 0}, {0.06, 0.015}, {0, 0.01}};
  const Shape plate = prism(outline, 0.004);
  for (int i = 0; i < 100; ++i) {
    const Vec3 d = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
    const Vec3 ad = d.cwiseAbs();
    EXPECT_NEAR(support(block, d), h.dot(ad), 1e-12);
    EXPECT_NEAR(support(rounded, d), (h - Vec3::Constant(0.003)).dot(ad) + 0.003, 1e-12);
    const double dxy = std::hypot(d.x(), d.y());
    EXPECT_NEAR(support(can, d), 0.03 * dxy + 0.02 * ad.z(), 1e-12);
    EXPECT_NEAR(support(rounded_can, d), 0.025 * dxy + 0.015 * ad.z() + 0.005, 1e-12);
    EXPECT_NEAR(support(cone, d), std::max(a.dot(d) + 0.015, b.dot(d) + 0.008), 1e-12);
    double best = -1e9;
    for (const Vec2& v : outline)
      for (double z : {-0.002, 0.002}) best = std::max(best, Vec3(v.x(), v.y(), z).dot(d));
    EXPECT_NEAR(support(plate, d), best, 1e-12);
  }
}

TEST(ShapeSupport, OtherKindsAlongTheAxes) {
  const double r = 0.04, t = 0.002;
  const Shape bowl = shell(r, 2 * t, 0.0);
  EXPECT_NEAR(support(bowl, -Vec3::UnitZ()), r + t, 1e-12) << "the bottom of the bowl";
  EXPECT_NEAR(support(bowl, Vec3::UnitZ()), t, 1e-12) << "the rounded rim at z = 0";
  EXPECT_NEAR(support(bowl, Vec3::UnitX()), r + t, 1e-12);
  const Shape long_bowl = shell(r, 2 * t, 0.0, Vec3(1.5, 1, 0.8));
  EXPECT_NEAR(support(long_bowl, Vec3::UnitX()), 1.5 * (r + t), 1e-12);
  EXPECT_NEAR(support(long_bowl, -Vec3::UnitY()), r + t, 1e-12);
  EXPECT_NEAR(support(long_bowl, -Vec3::UnitZ()), 0.8 * (r + t), 1e-12);

  const Shape cup = container(0.03, 0.04, 0.09, 0.004, 0.006);
  EXPECT_NEAR(support(cup, Vec3::UnitZ()), 0.09, 1e-12);
  EXPECT_NEAR(support(cup, -Vec3::UnitZ()), 0.0, 1e-12);
  EXPECT_NEAR(support(cup, Vec3::UnitX()), 0.04, 1e-12) << "the wider rim";
  const Shape vase = container(0.05, 0.02, 0.1, 0.004, 0.006);
  EXPECT_NEAR(support(vase, -Vec3::UnitY()), 0.05, 1e-12) << "the wider bottom";

  const double major = 0.03, minor = 0.005;
  const Shape ring = torus_arc(major, minor, kPi);
  EXPECT_NEAR(support(ring, Vec3::UnitX()), major + minor, 1e-4);
  EXPECT_NEAR(support(ring, -Vec3::UnitY()), major + minor, 1e-4);
  EXPECT_NEAR(support(ring, Vec3::UnitZ()), minor, 1e-12);
  const Shape half = torus_arc(major, minor, kPi / 2);
  EXPECT_NEAR(support(half, -Vec3::UnitY()), minor, 1e-12) << "the half ring with y >= 0 ends at y = 0";
  EXPECT_NEAR(support(half, Vec3::UnitY()), major + minor, 1e-4);
}

// --- construction -------------------------------------------------------------------------------------------

TEST(ShapeConstruction, ClampsAndRefusals) {
  EXPECT_DOUBLE_EQ(cylinder(0.01, 0.05, 0.02).rounding, 0.01) << "rounding at most the radius";
  EXPECT_DOUBLE_EQ(cylinder(0.05, 0.01, 0.02).rounding, 0.01) << "and at most the half height";
  EXPECT_DOUBLE_EQ(box(Vec3(0.04, 0.005, 0.02), 0.01).rounding, 0.005) << "at most the smallest half extent";
  EXPECT_DOUBLE_EQ(shell(0.03, 0.002, 0.05).cut, 0.03) << "the cut within the sphere";
  EXPECT_DOUBLE_EQ(shell(0.03, 0.002, -0.05).cut, -0.03);
  EXPECT_DOUBLE_EQ(torus_arc(0.03, 0.005, 4.0).arc, kPi) << "at most a full ring";
  EXPECT_DOUBLE_EQ(torus_arc(0.03, 0.005, -1.0).arc, 0.0);
  const Shape c = capsule(Vec3(0, 0, 0), Vec3(0.1, 0, 0), 0.01);
  EXPECT_EQ(c.kind, ShapeKind::kRoundCone);
  EXPECT_EQ(c.ra, c.rb);
  EXPECT_THROW(round_cone(Vec3::Zero(), Vec3(0.01, 0, 0), 0.03, 0.01), std::invalid_argument)
      << "one end sphere inside the other";
  EXPECT_THROW(capsule(Vec3::Zero(), Vec3::Zero(), 0.01), std::invalid_argument) << "a degenerate capsule";
  try {
    prism({{0, 0}, {1, 0}}, 0.01);
    ADD_FAILURE() << "a two-vertex polygon must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("3 vertices"), std::string::npos) << e.what();
  }
}

TEST(ShapeConstruction, KindNamesAreDistinct) {
  const std::vector<std::pair<ShapeKind, std::string>> names = {
      {ShapeKind::kRoundCone, "round_cone"}, {ShapeKind::kCylinder, "cylinder"}, {ShapeKind::kBox, "box"},
      {ShapeKind::kPrism, "prism"},          {ShapeKind::kShell, "shell"},       {ShapeKind::kContainer, "container"},
      {ShapeKind::kTorusArc, "torus_arc"}};
  for (const auto& [kind, name] : names) EXPECT_EQ(shape_kind_name(kind), name);
}

}  // namespace
}  // namespace affctx::sim
