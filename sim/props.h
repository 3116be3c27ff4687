// The task props of the manipulation trials, each with the point its task acts on:
//   peg     a peg standing half into a slot in a block (pound: drive it in); target: the peg's top centre
//   string  a string stretched between two posts (cut); target: the string's midpoint, on its axis
//   beans   a heap of beans (scoop); target: the heap's top, on the surface above its centre
// A prop is a ToolModel whose parts carry no affordance (label 0: the detector should find none on it), in a
// frame like a tool's (z up, resting on z = 0, its footprint's bounding box centred on the origin).
#pragma once

#include <string>
#include <vector>

#include "core/random.h"
#include "sim/tool_model.h"

namespace affctx::sim {

struct PropModel {
  std::string kind;          // "peg", "string", "beans"
  ToolModel model;           // model.category == kind
  Vec3 target = Vec3::Zero();  // prop frame
  int task_affordance = 0;   // the tool affordance the task needs: pound, cut or scoop
};

// "peg", "string", "beans".
const std::vector<std::string>& prop_kinds();

// Builds a prop of `kind` at real-world sizes from `rng`. Throws std::invalid_argument naming an unknown kind.
PropModel build_prop(const std::string& kind, Rng& rng);

}  // namespace affctx::sim
