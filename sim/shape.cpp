#include "sim/shape.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/rotation.h"

namespace affctx::sim {

namespace {


double dot2(const Vec2& v) { return v.dot(v); }
double sign(double x) { return x < 0 ? -1.0 : 1.0; }

// Exact distance to the solid cone frustum centred at the origin, axis z, from z = -h (radius r1) to z = +h
// (radius r2) (Quilez's capped cone).
double capped_cone(const Vec3& p, double h, double r1, double r2) {
  const Vec2 q(std::hypot(p.x(), p.y()), p.z());
  const Vec2 k1(r2, h), k2(r2 - r1, 2 * h);
  const Vec2 ca(q.x() - std::min(q.x(), q.y() < 0 ? r1 : r2), std::abs(q.y()) - h);
  const Vec2 cb = q - k1 + k2 * std::clamp((k1 - q).dot(k2) / dot2(k2), 0.0, 1.0);
  const double s = (cb.x() < 0 && ca.y() < 0) ? -1.0 : 1.0;
  return s * std::sqrt(std::min(dot2(ca), dot2(cb)));
}

// Exact signed distance to a simple polygon (any winding) in the plane (Quilez).
double polygon_distance(const std::vector<Vec2>& v, const Vec2& p) {
  double d = dot2(p - v[0]);
  double s = 1.0;
  for (size_t i = 0, j = v.size() - 1; i < v.size(); j = i, ++i) {
    const Vec2 e = v[j] - v[i], w = p - v[i];
    const Vec2 b = w - e * std::clamp(w.dot(e) / dot2(e), 0.0, 1.0);
    d = std::min(d, dot2(b));
    const bool c1 = p.y() >= v[i].y(), c2 = p.y() < v[j].y(), c3 = e.x() * w.y() > e.y() * w.x();
    if ((c1 && c2 && c3) || (!c1 && !c2 && !c3)) s = -s;
  }
  return s * std::sqrt(d);
}

double extrude(double d2, double z, double half_thickness) {
  const Vec2 w(d2, std::abs(z) - half_thickness);
  return std::min(std::max(w.x(), w.y()), 0.0) + w.cwiseMax(0.0).norm();
}

// A point of a bent prism in its flat coordinates (x, arc length across, offset from the bent mid-surface) and
// back. The bend is about the line y = 0, z = R (parallel to x): the prism curls up towards +z on both sides.
Vec3 unbend(const Vec3& p, double r) {
  const double across = std::atan2(p.y(), r - p.z()) * r;
  const double offset = r - std::hypot(p.y(), r - p.z());
  return {p.x(), across, offset};
}
Vec3 bend(const Vec3& flat, double r) {
  const double angle = flat.y() / r, rho = r - flat.z();
  return {flat.x(), rho * std::sin(angle), r - rho * std::cos(angle)};
}

double round_cone_distance(const Shape& s, const Vec3& p) {
  const Vec3 ba = s.b - s.a;
  const double l2 = ba.dot(ba), rr = s.ra - s.rb, a2 = l2 - rr * rr, il2 = 1.0 / l2;
  const Vec3 pa = p - s.a;
  const double y = pa.dot(ba), z = y - l2;
  const double x2 = (pa * l2 - ba * y).squaredNorm(), y2 = y * y * l2, z2 = z * z * l2;
  const double k = sign(rr) * rr * rr * x2;
  if (sign(z) * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - s.rb;
  if (sign(y) * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - s.ra;
  return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - s.ra;
}

double prism_distance(const Shape& s, const Vec3& p) {
  const Vec3 q = s.bend_radius > 0 ? unbend(p, s.bend_radius) : p;
  double d2 = polygon_distance(s.polygon, q.head<2>());
  for (const auto& hole : s.holes) d2 = std::max(d2, -polygon_distance(hole, q.head<2>()));
  return extrude(d2, q.z(), s.thickness / 2);
}

double shell_distance(const Shape& s, const Vec3& p) {
  const Vec3 q3 = p.cwiseQuotient(s.scale);
  const double r = s.radius, h = s.cut, t = s.wall / 2;
  const double w = std::sqrt(std::max(0.0, r * r - h * h));
  const Vec2 q(std::hypot(q3.x(), q3.y()), q3.z());
  const double d = (h * q.x() < w * q.y()) ? (q - Vec2(w, h)).norm() : std::abs(q.norm() - r);
  return (d - t) * s.scale.minCoeff();
}

double container_distance(const Shape& s, const Vec3& p) {
  const double outer = capped_cone(p - Vec3(0, 0, s.height / 2), s.height / 2, s.radius_bottom, s.radius_top);
  // The cavity: the wall's inner surface, from the floor's top to above the rim (so the top stays open).
  const double slope = (s.radius_top - s.radius_bottom) / s.height;
  const double z0 = s.floor, z1 = s.height + 0.01;
  const double r0 = s.radius_bottom + slope * z0 - s.wall, r1 = s.radius_bottom + slope * z1 - s.wall;
  const double inner = capped_cone(p - Vec3(0, 0, (z0 + z1) / 2), (z1 - z0) / 2, r0, r1);
  return std::max(outer, -inner);
}

double torus_arc_distance(const Shape& s, const Vec3& p_in) {
  Vec3 p = p_in;
  p.x() = std::abs(p.x());
  const Vec2 sc(std::sin(s.arc), std::cos(s.arc));
  const double k = (sc.y() * p.x() > sc.x() * p.y()) ? p.head<2>().dot(sc) : p.head<2>().norm();
  return std::sqrt(std::max(0.0, p.dot(p) + s.major * s.major - 2.0 * s.major * k)) - s.minor;
}

}  // namespace

double sdf(const Shape& s, const Vec3& p) {
  switch (s.kind) {
    case ShapeKind::kRoundCone:
      return round_cone_distance(s, p);
    case ShapeKind::kCylinder: {
      const Vec2 d(std::hypot(p.x(), p.y()) - (s.radius - s.rounding), std::abs(p.z()) - (s.half_height - s.rounding));
      return std::min(std::max(d.x(), d.y()), 0.0) + d.cwiseMax(0.0).norm() - s.rounding;
    }
    case ShapeKind::kBox: {
      const Vec3 q = p.cwiseAbs() - (s.half_extents - Vec3::Constant(s.rounding));
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - s.rounding;
    }
    case ShapeKind::kPrism:
      return prism_distance(s, p);
    case ShapeKind::kShell:
      return shell_distance(s, p);
    case ShapeKind::kContainer:
      return container_distance(s, p);
    case ShapeKind::kTorusArc:
      return torus_arc_distance(s, p);
  }
  return 1e9;
}

double support(const Shape& s, const Vec3& direction) {
  const Vec3 d = direction.normalized();
  const double dxy = std::hypot(d.x(), d.y());
  switch (s.kind) {
    case ShapeKind::kRoundCone:
      return std::max(s.a.dot(d) + s.ra, s.b.dot(d) + s.rb);
    case ShapeKind::kCylinder:
      return (s.radius - s.rounding) * dxy + (s.half_height - s.rounding) * std::abs(d.z()) + s.rounding;
    case ShapeKind::kBox:
      return (s.half_extents - Vec3::Constant(s.rounding)).dot(d.cwiseAbs()) + s.rounding;
    case ShapeKind::kPrism: {
      double best = -1e9;
      for (double z : {-s.thickness / 2, s.thickness / 2}) {
        for (size_t i = 0; i < s.polygon.size(); ++i) {
          const Vec2& v0 = s.polygon[i];
          const Vec2& v1 = s.polygon[(i + 1) % s.polygon.size()];
          // A bent edge is a curve: sample it every 2 mm (the hull's support is then within 0.1 mm).
          const int steps = s.bend_radius > 0 ? std::max(1, static_cast<int>((v1 - v0).norm() / 0.002)) : 1;
          for (int k = 0; k < steps; ++k) {
            const Vec2 v = v0 + (v1 - v0) * (static_cast<double>(k) / steps);
            const Vec3 flat(v.x(), v.y(), z);
            best = std::max(best, (s.bend_radius > 0 ? bend(flat, s.bend_radius) : flat).dot(d));
          }
        }
      }
      return best;
    }
    case ShapeKind::kShell: {
      // Support of the scaled set in d = support of the unscaled set in (scale * d).
      const Vec3 e = s.scale.cwiseProduct(d);
      const double r = s.radius, h = s.cut, t = s.wall / 2;
      const double w = std::sqrt(std::max(0.0, r * r - h * h));
      const double exy = std::hypot(e.x(), e.y()), en = e.norm();
      double best = h * e.z() + w * exy + t * en;  // the rounded rim
      if (en > 0 && r * e.z() / en <= h) best = std::max(best, (r + t) * en);
      return best;
    }
    case ShapeKind::kContainer:
      return std::max(s.radius_bottom * dxy, s.height * d.z() + s.radius_top * dxy);
    case ShapeKind::kTorusArc: {
      double best = -1e9;
      const int steps = 128;
      for (int k = 0; k <= steps; ++k) {
        const double phi = -s.arc + 2 * s.arc * k / steps;
        best = std::max(best, s.major * (std::sin(phi) * d.x() + std::cos(phi) * d.y()));
      }
      return best + s.minor;
    }
  }
  return 0;
}

bool on_container_outside(const Shape& s, const Vec3& p) {
  const double slope = (s.radius_top - s.radius_bottom) / s.height;
  const double outer = s.radius_bottom + slope * p.z();
  if (p.z() < s.floor / 2) return true;
  return std::hypot(p.x(), p.y()) > outer - s.wall / 2 && p.z() < s.height - s.wall / 4;
}

std::string shape_kind_name(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kRoundCone: return "round_cone";
    case ShapeKind::kCylinder: return "cylinder";
    case ShapeKind::kBox: return "box";
    case ShapeKind::kPrism: return "prism";
    case ShapeKind::kShell: return "shell";
    case ShapeKind::kContainer: return "container";
    case ShapeKind::kTorusArc: return "torus_arc";
  }
  return "?";
}

nlohmann::json shape_to_json(const Shape& s) {
  using nlohmann::json;
  const auto vec = [](const auto& v) {
    json out = json::array();
    for (int i = 0; i < v.size(); ++i) out.push_back(v[i]);
    return out;
  };
  const auto poly = [&](const std::vector<Vec2>& points) {
    json out = json::array();
    for (const Vec2& p : points) out.push_back(vec(p));
    return out;
  };
  json j;
  j["shape"] = shape_kind_name(s.kind);
  bool exact = true;
  switch (s.kind) {
    case ShapeKind::kRoundCone:
      j["a"] = vec(s.a);
      j["b"] = vec(s.b);
      j["ra"] = s.ra;
      j["rb"] = s.rb;
      break;
    case ShapeKind::kCylinder:
      j["radius"] = s.radius;
      j["half_height"] = s.half_height;
      j["rounding"] = s.rounding;
      break;
    case ShapeKind::kBox:
      j["half_extents"] = vec(s.half_extents);
      j["rounding"] = s.rounding;
      break;
    case ShapeKind::kPrism: {
      j["polygon"] = poly(s.polygon);
      json holes = json::array();
      for (const auto& h : s.holes) holes.push_back(poly(h));
      j["holes"] = holes;
      j["thickness"] = s.thickness;
      j["bend_radius"] = s.bend_radius;
      exact = s.holes.empty() && s.bend_radius == 0;
      break;
    }
    case ShapeKind::kShell:
      j["radius"] = s.radius;
      j["wall"] = s.wall;
      j["cut"] = s.cut;
      j["scale"] = vec(s.scale);
      exact = s.scale.minCoeff() == s.scale.maxCoeff();
      break;
    case ShapeKind::kContainer:
      j["radius_bottom"] = s.radius_bottom;
      j["radius_top"] = s.radius_top;
      j["height"] = s.height;
      j["wall"] = s.wall;
      j["floor"] = s.floor;
      exact = false;
      break;
    case ShapeKind::kTorusArc:
      j["major"] = s.major;
      j["minor"] = s.minor;
      j["arc"] = s.arc;
      break;
  }
  j["sdf_exact"] = exact;
  return j;
}

Shape shape_from_json(const nlohmann::json& j) {
  const auto number = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_number()) throw std::invalid_argument(std::string("shape: missing number '") + key + "'");
    return j[key].get<double>();
  };
  const auto vector = [&](const nlohmann::json& v, int n, const std::string& key) {
    if (!v.is_array() || static_cast<int>(v.size()) != n)
      throw std::invalid_argument("shape: '" + key + "' must be an array of " + std::to_string(n) + " numbers");
    Eigen::VectorXd out(n);
    for (int i = 0; i < n; ++i) {
      if (!v[i].is_number())
        throw std::invalid_argument("shape: '" + key + "' must be an array of " + std::to_string(n) + " numbers (entry " +
                                    std::to_string(i) + " is " + v[i].dump() + ")");
      out[i] = v[i].get<double>();
    }
    return out;
  };
  const auto vec3 = [&](const char* key) -> Vec3 {
    if (!j.contains(key)) throw std::invalid_argument(std::string("shape: missing '") + key + "'");
    return vector(j[key], 3, key);
  };
  const auto polygon = [&](const nlohmann::json& v, const std::string& key) {
    if (!v.is_array()) throw std::invalid_argument("shape: '" + key + "' must be an array of [x, y] points");
    std::vector<Vec2> out;
    for (const auto& point : v) out.push_back(vector(point, 2, key));
    return out;
  };
  if (!j.contains("shape") || !j["shape"].is_string()) throw std::invalid_argument("shape: missing 'shape'");
  const std::string kind = j["shape"];
  if (kind == "round_cone") return round_cone(vec3("a"), vec3("b"), number("ra"), number("rb"));
  if (kind == "cylinder") return cylinder(number("radius"), number("half_height"), number("rounding"));
  if (kind == "box") return box(vec3("half_extents"), number("rounding"));
  if (kind == "prism") {
    std::vector<std::vector<Vec2>> holes;
    if (j.contains("holes"))
      for (const auto& h : j["holes"]) holes.push_back(polygon(h, "holes"));
    if (!j.contains("polygon")) throw std::invalid_argument("shape: missing 'polygon'");
    return prism(polygon(j["polygon"], "polygon"), number("thickness"), number("bend_radius"), holes);
  }
  if (kind == "shell") return shell(number("radius"), number("wall"), number("cut"), vec3("scale"));
  if (kind == "container")
    return container(number("radius_bottom"), number("radius_top"), number("height"), number("wall"), number("floor"));
  if (kind == "torus_arc") return torus_arc(number("major"), number("minor"), number("arc"));
  throw std::invalid_argument("shape: unknown shape '" + kind + "'");
}

Shape round_cone(const Vec3& a, const Vec3& b, double ra, double rb) {
  if (!((b - a).norm() > std::abs(ra - rb)))
    throw std::invalid_argument("round_cone: one end sphere would contain the other");
  Shape s;
  s.kind = ShapeKind::kRoundCone;
  s.a = a;
  s.b = b;
  s.ra = ra;
  s.rb = rb;
  return s;
}
Shape capsule(const Vec3& a, const Vec3& b, double r) { return round_cone(a, b, r, r); }
Shape cylinder(double radius, double half_height, double rounding) {
  Shape s;
  s.kind = ShapeKind::kCylinder;
  s.radius = radius;
  s.half_height = half_height;
  s.rounding = std::min({rounding, radius, half_height});
  return s;
}
Shape box(const Vec3& half_extents, double rounding) {
  Shape s;
  s.kind = ShapeKind::kBox;
  s.half_extents = half_extents;
  s.rounding = std::min(rounding, half_extents.minCoeff());
  return s;
}
Shape prism(std::vector<Vec2> polygon, double thickness, double bend_radius, std::vector<std::vector<Vec2>> holes) {
  if (polygon.size() < 3) throw std::invalid_argument("prism: a polygon needs at least 3 vertices");
  Shape s;
  s.kind = ShapeKind::kPrism;
  s.polygon = std::move(polygon);
  s.holes = std::move(holes);
  s.thickness = thickness;
  s.bend_radius = bend_radius;
  return s;
}
Shape shell(double radius, double wall, double cut, const Vec3& scale) {
  Shape s;
  s.kind = ShapeKind::kShell;
  s.radius = radius;
  s.wall = wall;
  s.cut = std::clamp(cut, -radius, radius);
  s.scale = scale;
  return s;
}
Shape container(double radius_bottom, double radius_top, double height, double wall, double floor) {
  Shape s;
  s.kind = ShapeKind::kContainer;
  s.radius_bottom = radius_bottom;
  s.radius_top = radius_top;
  s.height = height;
  s.wall = wall;
  s.floor = floor;
  return s;
}
Shape torus_arc(double major, double minor, double arc) {
  Shape s;
  s.kind = ShapeKind::kTorusArc;
  s.major = major;
  s.minor = minor;
  s.arc = std::clamp(arc, 0.0, kPi);
  return s;
}

Vec3 sdf_gradient(const Shape& s, const Vec3& p) {
  const double h = 1e-6;
  Vec3 g;
  for (int a = 0; a < 3; ++a) {
    Vec3 e = Vec3::Zero();
    e[a] = h;
    g[a] = (sdf(s, p + e) - sdf(s, p - e)) / (2 * h);
  }
  return g;
}

}  // namespace affctx::sim
