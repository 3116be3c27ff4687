// The symbolic side of a frame: the detections as named PDDL objects with their affordances and places, the task
// props, and the relations a state keeper carried over; from it the problem file for the shipped domain
// (planning/affordance.pddl, compiled in), and goals from a small task language.
#pragma once

#include <array>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pddl/pddl.h"
#include "datasets/umd_format.h"
#include "model/predictor.h"

namespace affctx::arm {

// The shipped domain's text (planning/affordance.pddl, built into the library) and the domain parsed.
const std::string& affordance_domain_text();
const pddl::Domain& affordance_domain();

// One object of the scene, as the planner names it.
struct SceneObject {
  std::string name;      // PDDL object name: its class ("knife", "knife-2") or "object-<rank>"
  std::string category;  // the class-aware detector's class; "" when none was associated
  std::array<bool, kNumAffordances> affordances{};  // [a]: affordance id a + 1 is present
  int detection = -1;    // index into the frame's prediction objects; -1: not in this frame (a kept object)
  std::optional<Eigen::Vector3d> position;        // base frame: its centroid, where depth gave one
  std::optional<Eigen::Isometry3d> kept_grasp;    // a kept object: the TCP pose that let go of it (re-picks it)
  bool has(int affordance_id) const { return affordances.at(static_cast<size_t>(affordance_id - 1)); }
};

// A task prop: the peg (pound), the string (cut), the beans (scoop), at a point in the base frame.
struct SceneProp {
  std::string name;  // PDDL object name ("peg", "string-2")
  std::string kind;  // "peg" | "string" | "beans"
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

struct SymbolicScene {
  std::vector<SceneObject> objects;
  std::vector<SceneProp> props;
  // Facts beyond what the objects say: in / on / held relations and what was done to the props (pounded, ...),
  // from a state keeper. An object in no in / on / held relation stands on the table; nothing in or on an object
  // makes it empty; nothing held leaves the hand empty.
  std::vector<pddl::Atom> relations;
  const SceneObject* find(const std::string& name) const;
  const SceneProp* find_prop(const std::string& name) const;
};

struct SceneOptions {
  int min_pixels = 50;  // label pixels inside a box for an affordance to be present (as `affctx act`)
};

// The prediction's objects (rank order), each named by its class when `categories[i]` is not empty (the
// association with a class-aware detector; may be shorter than the objects), else "object-<rank>". positions[i],
// when given, is object i's centroid in the base frame.
SymbolicScene scene_from_prediction(const train::Prediction& prediction, const std::vector<std::string>& categories,
                                    const std::vector<std::optional<Eigen::Vector3d>>& positions,
                                    const SceneOptions& options = {});

// `base`, or the first of "base-2", "base-3", ... not in `taken`: how scene names stay unique.
std::string unique_name(const std::string& base, const std::set<std::string>& taken);

// Adds a prop named after its kind ("peg", then "peg-2", ...); kind must be peg, string or beans.
void add_prop(SymbolicScene& scene, const std::string& kind, const Eigen::Vector3d& position);

// The initial state: affordance and class facts, relations, on-table, empty, hand-empty, the props' kinds.
std::vector<pddl::Atom> initial_state(const SymbolicScene& scene);

// The goal language, clauses joined by "," or " and ":
//   in X C | on X S | held X | on-table X | pound P [T] | cut S [T] | scoop B [T]
// with object names of the scene, or ?names: variables over the scene's objects (existential, e.g. "in ?x ?c":
// any object into any container). The prop of pound / cut / scoop defaults to the only one of its kind; without a
// tool, any tool does. A text that starts with '(' is a PDDL goal, used as it is. Returns the goal as PDDL;
// throws std::invalid_argument naming the clause for an unknown verb, object or a wrong number of words.
std::string goal_to_pddl(const std::string& goal, const SymbolicScene& scene);

// problem.pddl for the shipped domain: objects, initial state, goal (PDDL text, e.g. goal_to_pddl's).
std::string problem_pddl(const SymbolicScene& scene, const std::string& goal_pddl,
                         const std::string& problem_name = "frame");

}  // namespace affctx::arm
