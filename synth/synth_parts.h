// The synthetic tools: each of the 17 categories is built from parts whose shape and height profile go with
// their affordance in every category (the paper's premise that affordance, not category, is what transfers):
//   grasp       handle: long capsule, rounded (cylindrical) and raised; or a loop (scissors, mug)
//   cut         blade: thin, flat, tapered; a saw's is long with teeth
//   scoop       small shallow concave ellipse at the end of a handle
//   contain     deep cavity inside a rim
//   pound       heavy raised block
//   support     flat wide plate
//   wrap-grasp  the outer wall of a round container
// Geometry is in object coordinates, in pixels of a 640x480 frame; heights are millimetres above the table.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/random.h"

namespace affctx::datasets {

enum class PartShape {
  kCapsule,  // handle: segment of `length` along the axis, radius width/2; rounded top
  kBlade,    // straight spine, edge tapering towards the tip; optional teeth on the edge
  kDish,     // ellipse length x width, concave: rim `height`, centre `height - depth`
  kCavity,   // disk of radius r_outer, floor `height - depth`, rising to the rim
  kRing,     // annulus r_inner..r_outer, rounded top of `height` (walls, rims, loop handles)
  kBlock,    // rectangle length x width, flat top with bevelled edges; optional bumps
  kPlate,    // rectangle length x width with rounded corners, flat and low; optional slots
};

struct Part {
  PartShape shape = PartShape::kCapsule;
  int affordance = 0;                // label id 1..7
  std::array<uint8_t, 7> ranks{};    // rank of each affordance on this part (affordance's own entry is 1)
  float cx = 0, cy = 0, angle = 0;   // placement in object coordinates (pixels, radians)
  float length = 0, width = 0;       // along / across the part's axis
  float r_inner = 0, r_outer = 0;    // kRing, kCavity
  float height = 0, depth = 0;       // mm
  float taper = 0;                   // kBlade: fraction of the width lost at the tip
  float teeth = 0, tooth_pitch = 0;  // kBlade: tooth depth and pitch (pixels); 0 = smooth edge
  float bumps = 0;                   // kBlock: bump height (mm) of a tenderizer's face
  float slots = 0;                   // kPlate: number of slots (a turner's)
  cv::Vec3f albedo{128, 128, 128};   // BGR, 0..255
  float texture = 0.1f;              // relative strength of the colour texture
  float shininess = 0;               // 0 matte .. 1 metal
};

// A tool: its parts, painted in order (a later part covers an earlier one where they overlap).
struct Tool {
  std::string category;
  std::vector<Part> parts;
  float radius = 0;  // largest distance of any part pixel from the object origin
};

// Builds instance `rng`-varied geometry and colours for a category (one of the 17 names); throws
// std::invalid_argument for another name.
Tool build_tool(const std::string& category, Rng& rng);

// Whether object point (x, y) lies on `part`, and if so its height above the table (mm).
bool part_height(const Part& part, float x, float y, float* height_mm);
// The same in the part's own frame: a along its axis from its centre, b across.
bool part_height_local(const Part& part, float a, float b, float* height_mm);
// Radius around (cx, cy) that holds the whole part (for quick rejection).
float part_extent(const Part& part);

}  // namespace affctx::datasets
