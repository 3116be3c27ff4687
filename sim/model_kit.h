// The building kit of the object models (sim/tool_model.cpp's 17 UMD categories, sim/unseen_models.cpp's unseen
// objects): materials by kind with their densities, a part at a pose with its affordance and ranks, the rank
// tables of label_rank.mat, and the handle and blade outlines several models share. Every function that takes an
// Rng draws from it in a fixed order, so a model is a function of its seed.
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "core/random.h"
#include "core/rotation.h"
#include "sim/tool_model.h"

namespace affctx::sim::kit {

using affctx::kPi;
constexpr double kSteel = 7800, kPlastic = 1150, kWood = 700, kCeramic = 2400, kRubber = 1100, kGlass = 2500,
                 kAluminium = 2700;

// Ranks of a part: its own affordance first, then plausible secondary uses, as label_rank.mat records them (the
// same table as the flat generator's).
inline std::array<uint8_t, 7> ranks_of(int primary, std::initializer_list<std::pair<int, int>> secondary) {
  std::array<uint8_t, 7> ranks{};
  ranks[primary - 1] = 1;
  for (const auto& [affordance, rank] : secondary) ranks[affordance - 1] = static_cast<uint8_t>(rank);
  return ranks;
}

inline const std::array<uint8_t, 7> kHandleRanks = ranks_of(kGrasp, {{kWrapGrasp, 2}});
inline const std::array<uint8_t, 7> kLoopRanks = ranks_of(kGrasp, {{kWrapGrasp, 3}});
inline const std::array<uint8_t, 7> kBladeRanks = ranks_of(kCut, {{kSupport, 2}});
inline const std::array<uint8_t, 7> kScoopRanks = ranks_of(kScoop, {{kContain, 2}});
inline const std::array<uint8_t, 7> kPoundRanks = ranks_of(kPound, {{kSupport, 2}});
inline const std::array<uint8_t, 7> kSupportRanks = ranks_of(kSupport, {{kScoop, 2}});
inline const std::array<uint8_t, 7> kContainRanks = ranks_of(kContain, {{kScoop, 2}});
inline const std::array<uint8_t, 7> kWallRanks = ranks_of(kWrapGrasp, {{kGrasp, 2}});
inline const std::array<uint8_t, 7> kRimRanks = ranks_of(kContain, {{kWrapGrasp, 2}});

inline double u(Rng& rng, double lo, double hi) { return rng.uniform(lo, hi); }

// Materials (linear albedo, shading, texture, density), each drawn from `rng`.
Material plastic(Rng& rng);
Material wood(Rng& rng);
Material handle_material(Rng& rng);  // wood, plastic or rubber
Material metal(Rng& rng);            // brushed steel
Material dark_metal(Rng& rng);
Material ceramic(Rng& rng);
Material utensil(Rng& rng);          // kitchen and garden tools: steel or plastic about as often
// A set-up surface (table, wall, floor, support): the albedo with a texture of that strength and feature size.
Material surface(const Vec3& albedo, Texture texture, double strength, double scale, double specular = 0.03);

Pose at(const Vec3& t, const Eigen::Matrix3d& r = Eigen::Matrix3d::Identity());
Eigen::Matrix3d rot_x(double a);
Eigen::Matrix3d rot_y(double a);
Eigen::Matrix3d rot_z(double a);

ToolPart part(std::string name, Shape shape, Pose pose, int affordance, std::array<uint8_t, 7> ranks,
              Material material);

// A round handle along -x from the origin, slightly tapered, its axis at height z.
ToolPart round_handle(Rng& rng, double length, double radius, double z, const Material& m);

// A flat handle (spoons, spatulas) along -x: a rounded outline of `length`, widening to `width` at its end.
ToolPart flat_handle(double length, double width, double neck, double thickness, double z, const Material& m);

// An outline with a pointed or rounded front end (shovels, trowels, turners), from x = 0 to length.
std::vector<Vec2> leaf_outline(double length, double width, double neck, double point);

// The rectangle x0..x1 by -half_width..half_width.
std::vector<Vec2> rect_outline(double x0, double x1, double half_width);

}  // namespace affctx::sim::kit
