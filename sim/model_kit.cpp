#include "sim/model_kit.h"

#include <algorithm>
#include <cmath>

#include "sim/colour.h"

namespace affctx::sim::kit {

Material surface(const Vec3& albedo, Texture texture, double strength, double scale, double specular) {
  Material m;
  m.albedo = albedo;
  m.texture = texture;
  m.texture_strength = strength;
  m.texture_scale = scale;
  m.specular = specular;
  m.shininess = 15;
  return m;
}

Material plastic(Rng& rng) {
  static const Vec3 palette[] = {srgb(25, 25, 28),   srgb(190, 35, 35),  srgb(35, 70, 170),  srgb(40, 140, 60),
                                 srgb(230, 190, 40), srgb(240, 240, 235), srgb(230, 110, 30), srgb(110, 60, 130),
                                 srgb(60, 60, 65),   srgb(20, 120, 150)};
  Material m;
  m.albedo = vary_colour(rng, palette[rng.next() % 10], 0.15);
  m.specular = u(rng, 0.05, 0.3);
  m.shininess = u(rng, 10, 60);
  m.texture = rng.bernoulli(0.3) ? Texture::kNoise : Texture::kPlain;
  m.texture_strength = u(rng, 0.03, 0.12);
  m.texture_scale = u(rng, 0.002, 0.01);
  m.density = kPlastic;
  return m;
}
Material wood(Rng& rng) {
  Material m;
  m.albedo = vary_colour(rng, srgb(170, 120, 70), 0.3);
  m.specular = u(rng, 0.02, 0.1);
  m.shininess = 10;
  m.texture = Texture::kWoodGrain;
  m.texture_strength = u(rng, 0.15, 0.35);
  m.texture_scale = u(rng, 0.003, 0.008);
  m.density = kWood;
  return m;
}
Material handle_material(Rng& rng) {
  if (rng.bernoulli(0.3)) return wood(rng);
  Material m = plastic(rng);
  if (rng.bernoulli(0.2)) m.density = kRubber;
  return m;
}
Material metal(Rng& rng) {
  Material m;
  const double grey = u(rng, 0.25, 0.6);
  m.albedo = vary_colour(rng, Vec3(grey, grey, grey * u(rng, 0.95, 1.05)), 0.05);
  m.specular = u(rng, 0.4, 0.9);
  m.shininess = u(rng, 30, 150);
  m.texture = Texture::kBrushed;
  m.texture_strength = u(rng, 0.03, 0.1);
  m.texture_scale = 0.001;
  m.density = kSteel;
  return m;
}
Material dark_metal(Rng& rng) {
  Material m = metal(rng);
  m.albedo *= u(rng, 0.3, 0.6);
  m.specular *= 0.6;
  return m;
}
Material ceramic(Rng& rng) {
  static const Vec3 palette[] = {srgb(235, 235, 230), srgb(200, 40, 40),  srgb(40, 80, 180),  srgb(230, 200, 60),
                                 srgb(60, 150, 80),   srgb(30, 30, 35),   srgb(240, 150, 60), srgb(150, 200, 230),
                                 srgb(180, 120, 180), srgb(120, 80, 50)};
  Material m;
  m.albedo = vary_colour(rng, palette[rng.next() % 10], 0.12);
  m.specular = u(rng, 0.2, 0.6);
  m.shininess = u(rng, 40, 120);
  m.texture = rng.bernoulli(0.25) ? Texture::kStripes : Texture::kPlain;
  m.texture_colour = vary_colour(rng, palette[rng.next() % 10], 0.1);
  m.texture_strength = 1;
  m.texture_scale = u(rng, 0.008, 0.02);
  m.density = kCeramic;
  return m;
}
Material utensil(Rng& rng) { return rng.bernoulli(0.6) ? metal(rng) : plastic(rng); }

Pose at(const Vec3& t, const Eigen::Matrix3d& r) {
  Pose p = Pose::Identity();
  p.linear() = r;
  p.translation() = t;
  return p;
}
Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d rot_y(double a) { return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); }

ToolPart part(std::string name, Shape shape, Pose pose, int affordance, std::array<uint8_t, 7> ranks,
              Material material) {
  ToolPart p;
  p.name = std::move(name);
  p.shape = std::move(shape);
  p.pose = pose;
  p.affordance = affordance;
  p.ranks = ranks;
  p.material = material;
  return p;
}

ToolPart round_handle(Rng& rng, double length, double radius, double z, const Material& m) {
  const double taper = u(rng, 0.8, 1.1);
  return part("handle", round_cone(Vec3(-length + radius, 0, z), Vec3(-radius * 0.5, 0, z), radius * taper, radius),
              Pose::Identity(), kGrasp, kHandleRanks, m);
}

ToolPart flat_handle(double length, double width, double neck, double thickness, double z, const Material& m) {
  std::vector<Vec2> outline;
  const int n = 10;
  for (int k = 0; k <= n; ++k) {  // the rounded end
    const double a = kPi / 2 + kPi * k / n;
    outline.emplace_back(-length + width / 2 + width / 2 * std::cos(a), width / 2 * std::sin(a));
  }
  outline.emplace_back(0.0, -neck / 2);
  outline.emplace_back(0.0, neck / 2);
  std::reverse(outline.begin(), outline.end());
  return part("handle", prism(outline, thickness), at(Vec3(0, 0, z)), kGrasp, kHandleRanks, m);
}

std::vector<Vec2> leaf_outline(double length, double width, double neck, double point) {
  std::vector<Vec2> v;
  const int n = 12;
  v.emplace_back(0, -neck / 2);
  for (int k = 0; k <= n; ++k) {  // right side, then around the front
    const double t = static_cast<double>(k) / n;
    const double x = length * (0.15 + 0.85 * t);
    const double half = width / 2 * (t < 0.6 ? std::sqrt(std::min(1.0, 0.25 + t / 0.6 * 0.75))
                                             : 1 - point * std::pow((t - 0.6) / 0.4, 2));
    v.emplace_back(x, -std::max(half, 0.003));
  }
  for (int k = n; k >= 0; --k) {
    const Vec2 mirror(v[k + 1].x(), -v[k + 1].y());
    v.push_back(mirror);
  }
  v.emplace_back(0, neck / 2);
  return v;
}

std::vector<Vec2> rect_outline(double x0, double x1, double half_width) {
  return {{x0, -half_width}, {x1, -half_width}, {x1, half_width}, {x0, half_width}};
}

}  // namespace affctx::sim::kit
