// The renderer's procedural surface colour (sim/render.cpp's internal part): a material's albedo at a point of
// its object, with its texture (value noise, wood grain, brushed metal, stripes) applied, and the fiducial
// markers printed on a turntable box's top. Pure functions of the material (or solid) and the point.
#pragma once

#include "sim/scene.h"

namespace affctx::sim {

// The albedo of `m` at `p`, a point in the frame of the object it covers (textures move with the object).
Vec3 textured_albedo(const Material& m, const Vec3& p);

// Fiducial markers (printed on white paper: a white margin, a black border, 4x4 bits) at the corners of a box
// top; `p` in the box frame. Returns false off the markers.
bool marker_albedo(const Solid& s, const Vec3& p, Vec3* albedo);

}  // namespace affctx::sim
