// The paper's state keeper: the terminal state of one plan carried into the next problem, because both detectors
// tend to miss an object that sits inside another. What is kept: the objects (name, class, affordances, last known
// position, and for one the arm let go of, the TCP pose that did so, which grasps it again), the props, and the
// relations (in, on, held, and what was done to the props). Saved atomically as JSON.
//
// Merging into a new frame's scene: a kept object that a new detection matches (the same class when both have one,
// else the nearest within match_distance) gives it its name; where seen and kept disagree, what is seen wins (its
// affordances; a matched object seen away from its kept place loses its kept relations and stands on the table)
// and the merge says so. A kept object the frame does not show stays with its last known place and relations.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "planning/symbolic_scene.h"

namespace affctx::arm {

struct KeptState {
  std::vector<SceneObject> objects;  // detection indices are meaningless here (-1)
  std::vector<SceneProp> props;
  std::vector<pddl::Atom> relations;  // in / on / held / pounded / severed / scooped
};

// Where execution left an object: its new centroid and the TCP pose that released it.
struct MovedObject {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::optional<Eigen::Isometry3d> release;
};

// The state after a plan: the scene's objects and props, the relations of `final_state` (a validator's terminal
// state), positions updated from `moved` (objects the arm carried; others keep theirs).
KeptState keep_state(const SymbolicScene& scene, const std::vector<pddl::Atom>& final_state,
                     const std::map<std::string, MovedObject>& moved = {});

// JSON {"format": "affctx-kept-state-1", "objects": [...], "props": [...], "relations": ["(in spoon bowl)", ...]}.
void save_kept_state(const std::filesystem::path& file, const KeptState& state);
// Throws std::runtime_error naming the file and key for a missing file, another format or a malformed entry.
KeptState load_kept_state(const std::filesystem::path& file);

struct MergeOptions {
  // m, horizontally (what the arm let go of over a container falls into it, which is not moving it): a seen object
  // within this of a kept one is the same (class unknown), or has not moved (class known)
  double match_distance = 0.05;
};

struct MergeResult {
  SymbolicScene scene;
  std::vector<std::string> report;  // one line per decision: matched, kept unseen, seen wins, new
};

MergeResult merge_kept_state(const SymbolicScene& seen, const KeptState& kept, const MergeOptions& options = {});

}  // namespace affctx::arm
