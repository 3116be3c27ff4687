// The affordance vocabulary of the UMD part-affordance dataset, which every part of the project speaks: label ids
// 0..7 (0 is background) in the dataset's order, their names, their keys for JSON/CSV/tables, and the colours of the
// paper's figures. The one definition: the renderer, the loader, the network, the evaluator and the arm use it.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace affctx {

enum Affordance : int {
  kBackground = 0,
  kGrasp = 1,
  kCut = 2,
  kScoop = 3,
  kContain = 4,
  kPound = 5,
  kSupport = 6,
  kWrapGrasp = 7,
};
constexpr int kNumAffordances = 7;  // without background
constexpr int kNumLabels = 8;       // with background

// "background", "grasp", ..., "wrap-grasp", indexed by label id 0..7.
const std::array<std::string, kNumLabels>& affordance_names();
// The same as keys for JSON, CSV and tables ("wrap_grasp"), indexed by label id 0..7.
const std::array<std::string, kNumLabels>& affordance_keys();
// Label id of an affordance name ("wrap-grasp" -> 7); throws std::invalid_argument for an unknown name.
int affordance_id(const std::string& name);

// Overlay colours of the paper's figures, RGB, indexed by label id (background is black and never drawn).
using Rgb = std::array<uint8_t, 3>;
const std::array<Rgb, kNumLabels>& affordance_colours_rgb();

}  // namespace affctx
