// A PDDL plan of the shipped domain (planning/affordance.pddl) run through the arm's primitives: each step becomes
// the primitive a person would script for it, from the objects' geometry in the frame (or, for a kept object not
// in view, the pose that let go of it), planned with IK from where the last step left the arm; the whole plan's
// motions are planned before the driver runs any (each pick's grasp is tried as it is and turned half a turn about
// its approach axis, in every combination, until all steps plan through). The first step that cannot be built,
// planned or executed stops the run and says why.
//   pick / pick-from / pick-off X   pick at X's grasp target
//   place-in X C / place-on X S     carry X at its grasp so that its centroid comes onto C's contain / S's support
//                                   place point
//   put-down X                      X's centroid back where it was picked
//   pound-with / cut-with / scoop-with T P   the tool primitive with T in the hand, onto the prop's position
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "robot/act.h"
#include "robot/driver.h"
#include "planning/state_keeper.h"

namespace affctx::arm {

struct StepExecution {
  pddl::PlanStep step;
  bool ok = false;
  std::string stage;    // "geometry" | "plan" | "execute" | "done"
  std::string message;  // why, when not ok
  Primitive primitive;
  PlannedPath path;
  // place-in / place-on / put-down: where it lets go of the object (the simulated arm's pose once it ran)
  std::optional<MovedObject> released;
};

struct PlanExecution {
  bool ok = false;
  int failed_step = -1;
  std::string message;  // "step 2 (place-in knife bowl): plan: ..." when not ok
  std::vector<StepExecution> steps;                 // those attempted, in order
  // Of them, those the driver ran to the end: 0 without a driver, or when a step's motion could not be planned
  // (the driver runs nothing before the whole plan's motions are planned).
  size_t executed = 0;
  std::map<std::string, MovedObject> moved;         // where the objects the arm let go of are now (planned
                                                    // where the driver did not run the step)
  Eigen::VectorXd q_end;                            // where the arm stopped
  JointTrajectory trajectory() const;               // every step's path, one after the other
};

// scene: the plan's objects (SceneObject::detection indexes `geometry`); geometry: per detection, its
// ObjectGeometry (object_geometry); driver: nullptr to plan only. A SimulatedArm driver gets every scene object
// with a position placed in its world and picks them up on closing, so its log shows what moved where.
PlanExecution execute_plan(const pddl::Plan& plan, const SymbolicScene& scene,
                           const std::map<int, ObjectGeometry>& geometry, const ActConfig& config,
                           const Eigen::VectorXd& q_start, ArmDriver* driver = nullptr);

}  // namespace affctx::arm
