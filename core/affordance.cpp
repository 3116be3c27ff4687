#include "core/affordance.h"

#include <stdexcept>

namespace affctx {

const std::array<std::string, kNumLabels>& affordance_names() {
  static const std::array<std::string, kNumLabels> names = {"background", "grasp",   "cut",     "scoop",
                                                            "contain",    "pound",   "support", "wrap-grasp"};
  return names;
}

const std::array<std::string, kNumLabels>& affordance_keys() {
  static const std::array<std::string, kNumLabels> keys = [] {
    std::array<std::string, kNumLabels> k = affordance_names();
    for (std::string& key : k)
      for (char& c : key)
        if (c == '-') c = '_';
    return k;
  }();
  return keys;
}

int affordance_id(const std::string& name) {
  const auto& names = affordance_names();
  for (int id = 0; id < kNumLabels; ++id) {
    if (names[id] == name) return id;
  }
  throw std::invalid_argument("unknown affordance '" + name + "'");
}

const std::array<Rgb, kNumLabels>& affordance_colours_rgb() {
  // The paper's figure legend: grasp red, cut green, scoop yellow, contain dark blue, pound purple, support
  // orange, wrap-grasp blue (lighter than contain's, so the two stay apart).
  static const std::array<Rgb, kNumLabels> colours = {{{0, 0, 0},
                                                       {255, 0, 0},
                                                       {0, 200, 0},
                                                       {255, 255, 0},
                                                       {0, 0, 139},
                                                       {128, 0, 128},
                                                       {255, 165, 0},
                                                       {0, 128, 255}}};
  return colours;
}

}  // namespace affctx
