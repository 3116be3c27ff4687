#include "planning/plan_execution.h"

#include <cmath>
#include <optional>
#include <stdexcept>

namespace affctx::arm {
namespace {

// What the hand holds between steps.
struct Hand {
  std::string object;
  Eigen::Isometry3d grasp = Eigen::Isometry3d::Identity();  // base_from_tcp when it closed
  Eigen::Vector3d picked_at = Eigen::Vector3d::Zero();      // the object's centroid then
};

Eigen::Isometry3d at(const Eigen::Vector3d& p) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = p;
  return pose;
}

}  // namespace

JointTrajectory PlanExecution::trajectory() const {
  JointTrajectory all;
  for (const auto& s : steps) {
    if (!s.ok) break;
    const double offset = all.duration();
    for (size_t k = all.samples.empty() ? 0 : 1; k < s.path.trajectory.samples.size(); ++k) {
      TrajectorySample sample = s.path.trajectory.samples[k];
      sample.time += offset;
      all.samples.push_back(std::move(sample));
    }
  }
  return all;
}

namespace {

// The plan's motions, planned but not run, and what each step picks up (a simulated arm attaches it on closing).
struct PlannedSteps {
  PlanExecution run;
  std::vector<std::string> picked;  // per step: the object a pick takes, "" for other steps
};

// One step's primitive, built from the scene's geometry and what the hand holds, or why it cannot be built.
struct BuiltStep {
  Primitive primitive;
  std::optional<Hand> hand_after;       // what the hand holds after the step
  std::optional<MovedObject> released;  // a place or put-down: where it lets go of the object
  std::optional<std::string> failure;   // why the step cannot be built (stage "geometry")
};

// What a step reads of the scene: its object and prop arguments, a detection's geometry.
struct StepScene {
  const pddl::PlanStep& step;
  const SymbolicScene& scene;
  const std::map<int, ObjectGeometry>& geometry;

  const SceneObject& object(size_t arg) const {
    if (arg >= step.args.size()) throw std::invalid_argument(step.text() + " has too few arguments");
    const SceneObject* o = scene.find(step.args[arg]);
    if (!o) throw std::invalid_argument("'" + step.args[arg] + "' is not an object of the scene");
    return *o;
  }
  const ObjectGeometry* geometry_of(const SceneObject& o) const {
    auto g = o.detection >= 0 ? geometry.find(o.detection) : geometry.end();
    return g == geometry.end() ? nullptr : &g->second;
  }
  Eigen::Vector3d prop_position(size_t arg) const {
    const SceneProp* p = arg < step.args.size() ? scene.find_prop(step.args[arg]) : nullptr;
    if (!p) throw std::invalid_argument(step.text() + ": no prop '" + (arg < step.args.size() ? step.args[arg] : "") + "'");
    return p->position;
  }
};

BuiltStep cannot(const std::string& why) {
  BuiltStep b;
  b.failure = why;
  return b;
}

// pick / pick-from / pick-off X: at X's grasp target, or (not in view) the kept grasp.
BuiltStep build_pick(const StepScene& s, const ActOptions& options, bool turned) {
  BuiltStep b;
  const SceneObject& o = s.object(0);
  Eigen::Isometry3d grasp;
  if (const ObjectGeometry* g = s.geometry_of(o)) {
    const GraspTarget target = grasp_target(*g, kGrasp);
    if (!target.ok()) return cannot(o.name + " grasp: " + target.message);
    grasp = target.base_from_tcp;
  } else if (o.kept_grasp) {
    grasp = *o.kept_grasp;
  } else {
    return cannot(o.name + " is not in view and no kept grasp says where to take it");
  }
  if (turned) grasp = half_turned(grasp);
  b.primitive = pick(grasp, options.primitives);
  b.hand_after = Hand{o.name, grasp, o.position.value_or(grasp.translation())};
  return b;
}

// place-in X C / place-on X S / put-down X: the held object's centroid onto the place point (put-down: back where
// it was picked).
BuiltStep build_place(const StepScene& s, const std::optional<Hand>& hand, const ActOptions& options) {
  BuiltStep b;
  const std::string& verb = s.step.action;
  if (!hand || hand->object != s.object(0).name) return cannot(s.object(0).name + " is not in the hand");
  Eigen::Vector3d point = hand->picked_at;
  if (verb != "put-down") {
    const SceneObject& target = s.object(1);
    const int affordance = verb == "place-in" ? kContain : kSupport;
    if (const ObjectGeometry* g = s.geometry_of(target)) {
      const PlaceTarget place = place_target(*g, affordance, options.targets);
      if (!place.ok()) return cannot(target.name + " place point: " + place.message);
      point = place.position;
    } else if (target.position) {
      point = *target.position;
    } else {
      return cannot(target.name + " has no known position");
    }
  }
  // The held object's centroid, carried rigidly at the grasp, is what comes onto the place point.
  const Eigen::Vector3d held_point = hand->grasp.inverse() * hand->picked_at;
  b.primitive = verb == "place-in" ? place_in(hand->grasp, point, held_point, options.primitives)
                                   : place_on(hand->grasp, point, held_point, options.primitives);
  Eigen::Isometry3d release = hand->grasp;
  for (const Waypoint& w : b.primitive.waypoints)
    if (w.gripper == GripperEvent::open) release = w.base_from_tcp;
  b.released = MovedObject{point, release};
  b.hand_after.reset();
  return b;
}

// pound-with / cut-with / scoop-with T P: the tool primitive with T in the hand, onto the prop's position.
BuiltStep build_tool_use(const StepScene& s, const std::optional<Hand>& hand, const ActOptions& options) {
  BuiltStep b;
  b.hand_after = hand;
  const std::string& verb = s.step.action;
  const SceneObject& tool = s.object(0);
  if (!hand || hand->object != tool.name) return cannot(tool.name + " is not in the hand");
  const ObjectGeometry* g = s.geometry_of(tool);
  if (!g) return cannot(tool.name + " is not in view: its functional part is unknown");
  const Eigen::Vector3d target = s.prop_position(1);
  GraspTarget grasp;
  grasp.status = GeometryStatus::kOk;
  grasp.base_from_tcp = hand->grasp;
  grasp.position = hand->grasp.translation();
  PrimitiveOptions o = options.primitives;
  o.tool_in_hand = true;
  if (verb == "cut-with") {
    const CutEdge edge = cut_edge(*g, &grasp);
    if (!edge.ok()) return cannot(tool.name + " cut edge: " + edge.message);
    b.primitive = cut(hand->grasp, edge.midpoint, edge.direction, target, o);
  } else {
    const int affordance = verb == "pound-with" ? kPound : kScoop;
    const FunctionalPoint f = functional_point(*g, affordance, &grasp);
    if (!f.ok()) return cannot(tool.name + " functional point: " + f.message);
    b.primitive = verb == "pound-with" ? pound(hand->grasp, f.point, target, o)
                                       : scoop(hand->grasp, f.point, target, target + Eigen::Vector3d(0, 0.15, 0), o);
  }
  return b;
}

BuiltStep build_step(const StepScene& s, const std::optional<Hand>& hand, const ActOptions& options, bool turned) {
  const std::string& verb = s.step.action;
  try {
    if (verb == "pick" || verb == "pick-from" || verb == "pick-off") return build_pick(s, options, turned);
    if (verb == "place-in" || verb == "place-on" || verb == "put-down") return build_place(s, hand, options);
    if (verb == "pound-with" || verb == "cut-with" || verb == "scoop-with") return build_tool_use(s, hand, options);
    return cannot("the arm has no primitive for '" + verb + "'");
  } catch (const std::invalid_argument& e) {
    return cannot(e.what());
  }
}

// Builds and plans every step in order from q_start. turned[i]: step i, a pick, grasps with the gripper turned half
// a turn (the fingers are symmetric: the same grasp, other joint angles for it and for everything it carries).
PlannedSteps plan_steps(const pddl::Plan& plan, const SymbolicScene& scene,
                        const std::map<int, ObjectGeometry>& geometry, const ActConfig& config,
                        const Eigen::VectorXd& q_start, GripperState gripper, const std::vector<bool>& turned) {
  PlannedSteps planned;
  PlanExecution& run = planned.run;
  run.q_end = q_start;
  std::optional<Hand> hand;
  const ActOptions& options = config.act;

  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const pddl::PlanStep& step = plan.steps[i];
    StepExecution exec;
    exec.step = step;
    const auto stop = [&](const std::string& stage, const std::string& why) {
      exec.stage = stage;
      exec.message = why;
      run.steps.push_back(exec);
      run.failed_step = static_cast<int>(i);
      run.message = "step " + std::to_string(i + 1) + " " + step.text() + ": " + stage + ": " + why;
      return planned;
    };

    // Build the step's primitive.
    const BuiltStep built = build_step({step, scene, geometry}, hand, options, turned[i]);
    if (built.failure) return stop("geometry", *built.failure);

    exec.primitive = built.primitive;
    exec.path = plan_cartesian_path(config.arm, run.q_end, gripper, built.primitive.waypoints, options.path);
    if (!exec.path.ok)
      return stop("plan", exec.path.failure ? exec.path.failure->message : "the path could not be planned");
    if (!exec.path.trajectory.samples.empty()) {
      run.q_end = exec.path.trajectory.samples.back().q;
      gripper = exec.path.trajectory.samples.back().gripper;
    }
    if (built.released) run.moved[step.args[0]] = *built.released;
    exec.released = built.released;
    planned.picked.push_back(step.action.rfind("pick", 0) == 0 && built.hand_after ? built.hand_after->object : "");
    hand = built.hand_after;
    exec.ok = true;
    exec.stage = "done";
    run.steps.push_back(std::move(exec));
  }
  run.ok = true;
  return planned;
}

}  // namespace

PlanExecution execute_plan(const pddl::Plan& plan, const SymbolicScene& scene,
                           const std::map<int, ObjectGeometry>& geometry, const ActConfig& config,
                           const Eigen::VectorXd& q_start, ArmDriver* driver) {
  const GripperState gripper = driver ? driver->gripper() : GripperState::open;
  // Every combination of the picks' two grasp turns (a grasp that reaches may lead to a carry or a stroke that does
  // not), up to 2^6, until one plans through; else the one that got furthest says why.
  constexpr size_t kMaxTurnedPicks = 6;
  std::vector<size_t> picks;
  for (size_t i = 0; i < plan.steps.size(); ++i)
    if (plan.steps[i].action.rfind("pick", 0) == 0 && picks.size() < kMaxTurnedPicks) picks.push_back(i);
  PlannedSteps best;
  for (size_t c = 0; c < (size_t{1} << picks.size()); ++c) {
    std::vector<bool> turned(plan.steps.size(), false);
    for (size_t b = 0; b < picks.size(); ++b) turned[picks[b]] = (c >> b) & 1;
    PlannedSteps planned = plan_steps(plan, scene, geometry, config, q_start, gripper, turned);
    if (c == 0 || planned.run.ok || planned.run.failed_step > best.run.failed_step) best = std::move(planned);
    // A step that cannot be built (no geometry, not in the hand) fails whichever way the gripper turns.
    if (best.run.ok || best.run.steps.back().stage == "geometry") break;
  }
  PlanExecution run = std::move(best.run);
  if (!run.ok || !driver) return run;

  // Run the planned motions, in order.
  auto* simulated = dynamic_cast<SimulatedArm*>(driver);
  if (simulated)
    for (const auto& o : scene.objects)
      if (o.position) simulated->place_object(o.name, at(*o.position));
  for (size_t i = 0; i < run.steps.size(); ++i) {
    StepExecution& exec = run.steps[i];
    const std::string& picked = best.picked[i];
    if (simulated && !picked.empty()) {
      const SceneObject* o = scene.find(picked);
      Eigen::Isometry3d pose = at(o && o->position ? *o->position : exec.primitive.waypoints[1].base_from_tcp.translation());
      try {
        pose = simulated->object_pose(picked);  // where it stands now (an earlier step may have moved it)
      } catch (const std::out_of_range&) {
      }
      simulated->grasp_on_close(picked, pose);
    }
    const ExecutionResult result = driver->execute(exec.path.trajectory);
    if (!result.ok) {
      exec.ok = false;
      exec.stage = "execute";
      exec.message = result.error;
      run.steps.resize(i + 1);
      run.ok = false;
      run.failed_step = static_cast<int>(i);
      run.message = "step " + std::to_string(i + 1) + " " + exec.step.text() + ": execute: " + result.error;
      return run;
    }
    ++run.executed;
    // Where the simulated arm let go of an object: its pose after the opening.
    const std::string& verb = exec.step.action;
    if (simulated && (verb == "place-in" || verb == "place-on" || verb == "put-down")) {
      const Eigen::Vector3d now = simulated->object_pose(exec.step.args[0]).translation();
      run.moved[exec.step.args[0]].position = now;
      if (exec.released) exec.released->position = now;
    }
  }
  return run;
}

}  // namespace affctx::arm
