// The solid primitives the synthetic tools are built from, as signed distance functions (negative inside) in
// each primitive's own frame, in metres. The renderer sphere-traces them, the dataset labels a pixel by the part
// whose surface it hit, and the arm issues' checks read the same parameters back from the scene JSON.
//
// Distances are exact (|sdf| is the Euclidean distance to the surface) for kRoundCone, kCylinder, kBox, kTorusArc
// and an unbent kPrism without holes; the others are lower bounds that are exact near the surface away from
// edges (a CSG difference, a scaled shell, a bent prism): sphere tracing only needs a lower bound.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

namespace affctx::sim {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Pose = Eigen::Isometry3d;  // maps a point of the child frame into the parent frame

enum class ShapeKind {
  kRoundCone,  // the hull of two spheres: centres a, b, radii ra, rb (a capsule when ra == rb): handles, loops
  kCylinder,   // axis z, radius, half-height h, edges rounded by `rounding`: heads, cans, shafts
  kBox,        // half extents, edges rounded by `rounding`: heads, blocks, plates
  kPrism,      // a polygon in the xy-plane (counter-clockwise), holes cut through, extruded to thickness in z,
               // optionally bent about the x axis (bend_radius > 0: the centre of the bend at z = +bend_radius):
               // blades, toothed blades, turner and shovel plates, trowel blades
  kShell,      // a hollow sphere (radius, wall thickness) cut by the plane z = cut (kept below), scaled by
               // `scale` per axis after that: bowls, spoon and ladle bowls, scoop dishes
  kContainer,  // an open frustum with a floor: outer radius radius_bottom at z = 0, radius_top at z = height,
               // wall thickness, floor thickness: cups, mugs, pots
  kTorusArc,   // a tube of radius `minor` about a circle of radius `major` in the xy-plane, the arc |angle| <= arc
               // from the +y axis (arc = pi: a full ring): mug handles, scissor rings
};

struct Shape {
  ShapeKind kind = ShapeKind::kBox;
  // kRoundCone
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();
  double ra = 0, rb = 0;
  // kCylinder, kBox, kShell
  double radius = 0, half_height = 0, rounding = 0;
  Vec3 half_extents = Vec3::Zero();
  // kPrism
  std::vector<Vec2> polygon;
  std::vector<std::vector<Vec2>> holes;
  double thickness = 0, bend_radius = 0;
  // kShell
  double wall = 0, cut = 0;
  Vec3 scale = Vec3::Ones();
  // kContainer
  double radius_bottom = 0, radius_top = 0, height = 0, floor = 0;
  // kTorusArc
  double major = 0, minor = 0, arc = 0;
};

// Signed distance (metres) of point p, given in the shape's frame.
double sdf(const Shape& shape, const Vec3& p);
// Its gradient by central differences (step 1e-6 m): the outward normal at a surface point.
Vec3 sdf_gradient(const Shape& shape, const Vec3& p);

// max over the points of the shape of p . direction (its support function), for a direction in the shape's
// frame; exact for the convex shapes, and the support of the shape's convex hull for the others (computed from
// their rims and vertices, to within 0.1 mm).
double support(const Shape& shape, const Vec3& direction);

// For kContainer: whether a surface point p (shape frame) lies on the outside of the wall (true) or on the
// inside, the floor's top or the rim (false).
bool on_container_outside(const Shape& shape, const Vec3& p);

// The name used in the scene JSON ("round_cone", "cylinder", ...).
std::string shape_kind_name(ShapeKind kind);

// The shape's parameters as JSON: {"shape": name, ...parameters..., "sdf_exact": bool} (see scene_json.h).
nlohmann::json shape_to_json(const Shape& shape);

// The inverse of shape_to_json; throws std::invalid_argument naming the field that is missing or wrong.
Shape shape_from_json(const nlohmann::json& j);

// Convenience constructors (all dimensions in metres).
Shape round_cone(const Vec3& a, const Vec3& b, double ra, double rb);
Shape capsule(const Vec3& a, const Vec3& b, double r);
Shape cylinder(double radius, double half_height, double rounding = 0);
Shape box(const Vec3& half_extents, double rounding = 0);
Shape prism(std::vector<Vec2> polygon, double thickness, double bend_radius = 0,
            std::vector<std::vector<Vec2>> holes = {});
Shape shell(double radius, double wall, double cut, const Vec3& scale = Vec3::Ones());
Shape container(double radius_bottom, double radius_top, double height, double wall, double floor);
Shape torus_arc(double major, double minor, double arc);

}  // namespace affctx::sim
