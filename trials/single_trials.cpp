// The single tasks: seen, multiple, unseen, task. One detection chosen by `affctx act`'s perception, its primitive
// judged on the truth as planned, then run on the simulated arm and judged as executed.
#include <map>
#include <string>
#include <vector>

#include "core/pose.h"
#include "robot/arm_model.h"
#include "trials/trial_run.h"

namespace affctx::arm::trial_run {
namespace {

// The paper's small cuboid (3 cm) held from above: its centre half its height back along the approach from its
// bottom (the TCP frame's z points down, out of the fingers).
const Eigen::Vector3d kCuboidHalfHeight(0, 0, 0.015);

// Plan: the planned motion judged on the truth before any IK: the grasp where the fingers will close, the
// release point, the tool's true region along its planned contacts. A wrong target is a wrong plan.
// needed: the task's affordances (needed_affordances); prop: the task's prop among the objects, -1 when none.
Check check_planned(const Primitive& planned, bool place, const std::vector<TrueObject>& objects, int target,
                    int prop, const std::vector<int>& needed, const TrialOptions& options, nlohmann::json& log) {
  const ActConfig& config = options.config;
  const int first_affordance = needed.front();
  const int grasp_on = first_affordance;  // a pick's or a tool task's grasp (unused by the places)
  Check planned_check;
  planned_check.ok = true;
  if (place) {
    const int release = event_waypoint(planned, GripperEvent::open);
    const Eigen::Isometry3d& tcp = planned.waypoints.at(static_cast<size_t>(release)).base_from_tcp;
    planned_check = check_place(objects[target], first_affordance, tcp * config.act.held_point,
                                tcp * (config.act.held_point - kCuboidHalfHeight), options.checks);
  } else {
    const int close = event_waypoint(planned, GripperEvent::close);
    const Eigen::Isometry3d& grasp = planned.waypoints.at(static_cast<size_t>(close)).base_from_tcp;
    log["grasp"] = vec3_to_json(grasp.translation());
    planned_check = check_grasp(objects[target], grasp_on, grasp, options.checks);
    if (planned_check.ok && prop >= 0) {
      const Eigen::Isometry3d tcp_from_tool = grasp.inverse() * objects[target].base_from_object;
      std::vector<Eigen::Isometry3d> tool_poses;
      for (const auto& tcp : swept_waypoints(planned, static_cast<size_t>(close))) tool_poses.push_back(tcp * tcp_from_tool);
      planned_check =
          check_tool_use(objects[target], needed.back(), tool_poses, objects[static_cast<size_t>(prop)], options.checks);
    }
  }
  return planned_check;
}

// The simulated arm for the task: for a place, closed on the paper's small cuboid; else to take `object` on closing.
SimulatedArm task_arm(const ActConfig& config, bool place, const TrueObject& object) {
  SimulatedArm arm(config.arm, config.arm.ready, place ? GripperState::closed : GripperState::open);
  if (place) {
    // The paper's small cuboid, held from above: its bottom centre `held_point` out along the approach.
    arm.attach("cuboid", arm.tcp_pose() * Eigen::Translation3d(config.act.held_point));
  } else {
    arm.grasp_on_close(object.name, object.base_from_object);
  }
  return arm;
}

// Act: the task's check on the truth as executed (the arm's log replayed in rp).
Check check_executed_task(Task task_kind, Replay& rp, const SimulatedArm& arm, const std::vector<TrueObject>& objects,
                          int target, int prop, const std::vector<int>& needed, const TrialOptions& options,
                          nlohmann::json& log) {
  const ActConfig& config = options.config;
  const int first_affordance = needed.front();
  Check task;
  switch (task_kind) {
    case Task::kGrasp:
    case Task::kWrapGrasp: {
      // The object must have come up with the hand.
      const double lifted = rp.final_poses[target].translation().z() - objects[target].base_from_object.translation().z();
      task.ok = lifted > 0.5 * config.act.primitives.lift_height;
      task.kind = task.ok ? "" : "grasp-dropped";
      task.message = rp.grasps.front().message + "; lifted " + format_fixed(lifted * 100, 1) + " cm";
      break;
    }
    case Task::kContain:
    case Task::kSupport: {
      const Eigen::Isometry3d bottom = arm.object_pose("cuboid");
      const Eigen::Vector3d centre = bottom * -kCuboidHalfHeight;
      task = check_place(objects[target], first_affordance, bottom.translation(), centre, options.checks);
      log["released_bottom"] = vec3_to_json(bottom.translation());
      break;
    }
    case Task::kPound:
    case Task::kCut:
    case Task::kScoop: {
      task = check_tool_use(objects[target], needed.back(), rp.held_poses[target], objects[static_cast<size_t>(prop)],
                            options.checks);
      break;
    }
  }
  return task;
}

}  // namespace

void run_single(TrialResult& r, const sim::TabletopScene& scene, const sim::TabletopFrame& frame,
                const TrialMethod& method, const TrialOptions& options, Rng& noise) {
  const ActConfig& config = options.config;
  const Camera camera = scene_camera(scene, config.act.world_from_base);
  std::vector<TrueObject> objects = true_objects(scene, config.act.world_from_base);
  const int target = 0;  // the case's object is the scene's first
  const int prop = r.c.prop.empty() ? -1 : find_category(objects, r.c.prop);
  const train::Prediction prediction = method.truth() ? truth_prediction(scene, frame) : method.predict(frame.bgr, frame.depth);
  ActRequest request;
  request.task = parse_task(r.c.task);
  // The peg's or the string's position comes from a fiducial marker in the paper: here, the truth.
  if (prop >= 0) request.target = objects[static_cast<size_t>(prop)].prop_target;
  ActOutcome outcome = perceive(prediction, frame.depth, camera, request, config);
  nlohmann::json& log = r.log;
  log["detections"] = prediction.objects.size();
  log["inference_s"] = prediction.seconds;
  std::vector<SweptSample> samples;
  const auto picture = [&]() {
    if (options.pictures) r.picture = trial_picture(frame, prediction, outcome.object >= 0 ? &outcome : nullptr,
                                                    camera, samples, r);
  };

  // Perception: a detection with the task's affordances, on the right object.
  if (outcome.stage == "perception") {
    fail(r, "perception", "no-detection", outcome.message);
    return picture();
  }
  log["chosen"] = outcome.object;
  // The task's affordances: what it acts on first (the grasp, or the place's region), then a tool's part.
  const std::vector<int> needed = needed_affordances(request.task);
  const int first_affordance = needed.front();
  const int on = detection_object(prediction, outcome.object, first_affordance, frame.instance, objects);
  log["chosen_on"] = on >= 0 ? objects[static_cast<size_t>(on)].name : "";
  if (on != target) {
    fail(r, "perception", "wrong-object",
         "the chosen detection's " + affctx::affordance_names()[first_affordance] + " pixels lie on " +
             (on >= 0 ? objects[static_cast<size_t>(on)].name : std::string("no object")) + ", not " +
             objects[target].name);
    return picture();
  }
  // Plan: the geometry's targets, then the planned motion on the truth.
  if (!outcome.ok) {
    fail(r, "plan", "geometry", outcome.message);
    return picture();
  }
  log["target"] = vec3_to_json(outcome.target);
  const bool place = request.task == Task::kContain || request.task == Task::kSupport;
  const int grasp_on = first_affordance;  // a pick's or a tool task's grasp (unused by the places)
  const Check planned_check = check_planned(outcome.primitive, place, objects, target, prop, needed, options, log);
  if (!planned_check.ok) {
    fail(r, "plan", planned_check.kind, "planned: " + planned_check.message);
    return picture();
  }
  // Act: IK, the joint limits, collisions, the task's check on the truth as executed.
  plan(outcome, config, config.arm.ready);
  if (!outcome.path.ok) {
    fail(r, "act", "ik", outcome.path.failure ? outcome.path.failure->message : "no path");
    return picture();
  }
  jitter(objects, options, noise);
  SimulatedArm arm = task_arm(config, place, objects[target]);
  std::map<std::string, int> object_of_name;
  for (size_t k = 0; k < objects.size(); ++k) object_of_name[objects[k].name] = static_cast<int>(k);
  const ExecutionResult executed = arm.execute(outcome.path.trajectory);
  if (!executed.ok) {
    fail(r, "act", "joint-limit", executed.error);
    return picture();
  }
  Replay rp = replay(arm, object_of_name, objects, options, noise, grasp_on);
  samples = rp.samples;
  std::vector<int> allowed = {target};
  if (prop >= 0) allowed.push_back(prop);
  if (!place) {
    if (rp.grasps.empty()) {
      fail(r, "act", "grasp-none", "the gripper never closed on " + objects[target].name);
      return picture();
    }
    if (!rp.grasps.front().ok) {
      fail(r, "act", rp.grasps.front().kind, rp.grasps.front().message);
      return picture();
    }
  }
  const Check collision = check_collisions(rp.samples, objects, allowed, options.checks);
  if (!collision.ok) {
    fail(r, "act", collision.kind, collision.message);
    return picture();
  }
  const Check task = check_executed_task(request.task, rp, arm, objects, target, prop, needed, options, log);
  if (!task.ok) fail(r, "act", task.kind, task.message);
  else succeed(r, task.message);
  picture();
}

}  // namespace affctx::arm::trial_run
