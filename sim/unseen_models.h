// Objects that never appear in training, for the trials' unseen class: each at real-world sizes, its parts
// labelled with the UMD affordances a person would give them, as a ToolModel in the tool frame of
// sim/tool_model.h (resting stably, footprint centred).
//
//   object          part (affordance)                                              why
//   screwdriver     handle (grasp); shaft, tip (cut)                               the thin metal part beyond a
//                                                                                  handle is a knife's blade to
//                                                                                  UMD (no poke/turn label); its
//                                                                                  tip can cut a string
//   bottle          body, shoulder, neck: outside (wrap-grasp), inside (contain)   held around the body; holds
//                                                                                  liquid
//   computer_mouse  body, wheel (wrap-grasp)                                       held under the palm
//   plate           well, foot (support)                                           food rests on it
//   jar             wall: inside (contain), outside (wrap-grasp); thread (wrap-g.) a cup without a handle
//   can             wall: inside (contain), outside (wrap-grasp); rims (wrap-g.)   an opened can
//   griddle_turner  handle (grasp); blade (support)                                a wide turner
//   grill_spatula   handle (grasp); neck, blade (support)                          a long turner
//   pie_server      handle (grasp); neck, blade (support); serrated edge (cut)     lifts a slice it has cut
//   letter_opener   handle (grasp); blade (cut)                                    a blunt knife
#pragma once

#include <string>
#include <vector>

#include "core/random.h"
#include "sim/tool_model.h"

namespace affctx::sim {

// The ten names above, in that order.
const std::vector<std::string>& unseen_object_names();

bool is_unseen_object(const std::string& name);

// Builds an instance of an unseen object from `rng` (geometry, materials, then the resting pose, as
// build_tool_model does). Throws std::invalid_argument naming an unknown object.
ToolModel build_unseen_model(const std::string& name, Rng& rng);

}  // namespace affctx::sim
