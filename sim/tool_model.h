// A synthetic tool in 3D: parts built from sim/shape.h primitives, each carrying one affordance of the UMD
// vocabulary (a container's wall two: its inside and its outside), at real-world sizes per category, and its
// resting pose on a flat support.
//
// The tool frame: z up, the support plane at z = 0, the tool resting on it (its lowest point at z = 0 exactly),
// its footprint's bounding box centred on the origin. "Resting" means a stable equilibrium: the pose is a local
// minimum of the centre of mass's height over all orientations (found from the design pose by a local search on
// the sphere of up directions), so the centre of mass lies over the polygon of the contact points.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/affordance.h"
#include "core/random.h"
#include "sim/shape.h"

namespace affctx::sim {

enum class Texture { kPlain, kNoise, kWoodGrain, kBrushed, kStripes };

// Linear RGB albedo in [0, 1]; specular weight and Blinn-Phong exponent; density for the centre of mass.
struct Material {
  Vec3 albedo{0.5, 0.5, 0.5};
  double specular = 0.05, shininess = 20;
  Texture texture = Texture::kPlain;
  double texture_strength = 0, texture_scale = 0.01;  // relative amplitude, feature size (m)
  Vec3 texture_colour{0, 0, 0};                         // stripes: the second colour
  double density = 1000;                                // kg/m^3
};

struct ToolPart {
  std::string name;  // "handle", "blade", "head", "bowl", "wall", "loop", ...
  Shape shape;
  Pose pose = Pose::Identity();        // part frame -> tool frame
  int affordance = 0;                  // label id 1..7 of the part's surface
  std::array<uint8_t, 7> ranks{};      // label_rank.mat entries of its pixels (its own affordance ranked 1)
  int outside_affordance = 0;          // kContainer: the label of the wall's outside (0: same as `affordance`)
  std::array<uint8_t, 7> outside_ranks{};
  Material material;
};

struct ToolModel {
  std::string category;
  std::vector<ToolPart> parts;
  Vec3 center_of_mass = Vec3::Zero();  // tool frame
  double mass = 0;                     // kg
  Vec3 aabb_min = Vec3::Zero(), aabb_max = Vec3::Zero();  // tool frame bounding box
};

// The label and ranks of a surface point p (tool frame) that lies on part k.
int part_label_at(const ToolPart& part, const Vec3& p_tool, const std::array<uint8_t, 7>** ranks);

// Signed distance of a tool-frame point to the whole tool (the minimum over its parts); `part` (optional) gets
// the index of the nearest part.
double tool_sdf(const ToolModel& tool, const Vec3& p, int* part = nullptr);

// max over the tool's points of p . direction (tool frame).
double tool_support(const ToolModel& tool, const Vec3& direction);

// The 17 UMD categories, alphabetically.
const std::vector<std::string>& tool_categories();

// Builds an instance of a category (one of the 17 UMD names) from `rng`: geometry at real-world sizes, colours
// and materials, then the resting pose and the tool frame above. Throws std::invalid_argument for another name.
ToolModel build_tool_model(const std::string& category, Rng& rng);

// Mass and centre of mass (uniform density per part) by sampling each part's volume on a grid fine enough for
// its thinnest dimension; sets tool.mass and tool.center_of_mass.
void compute_mass_properties(ToolModel& tool);

// Turns the tool into its resting pose: from the current orientation, the local minimum of the centre of mass
// height, then the tool frame conventions above (lowest point at z = 0, footprint centred). Returns the
// rotation applied (old tool frame -> new).
Eigen::Matrix3d settle_tool(ToolModel& tool);

}  // namespace affctx::sim
