#include "trials/trials.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>

#include <opencv2/imgproc.hpp>

#include "planning/association.h"
#include "robot/camera.h"
#include "robot/driver.h"
#include "planning/plan_execution.h"
#include "planning/state_keeper.h"
#include "planning/symbolic_scene.h"
#include "planning/task_planning.h"
#include "datasets/label_overlay.h"
#include "datasets/umd_format.h"
#include "sim/scene_json.h"

namespace affctx::arm {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPi = 3.14159265358979323846;

// The paper's small cuboid (3 cm) held from above: its centre half its height back along the approach from its
// bottom (the TCP frame's z points down, out of the fingers).
const Eigen::Vector3d kCuboidHalfHeight(0, 0, 0.015);

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// FNV-1a of the case's id, mixed with the seed and the trial: every method sees the same scene for a trial.
uint64_t scene_seed(const TrialCase& c, int trial, uint64_t seed) {
  uint64_t h = 1469598103934665603ull;
  for (char ch : c.id()) h = (h ^ static_cast<uint8_t>(ch)) * 1099511628211ull;
  h ^= seed * 0x9E3779B97F4A7C15ull;
  h ^= static_cast<uint64_t>(trial + 1) * 0xC2B2AE3D27D4EB4Full;
  return h ^ (h >> 31);
}


// The UMD categories without `affordance` (the multiple scenario's distractors).
std::vector<std::string> categories_without(int affordance) {
  std::vector<std::string> out;
  for (size_t k = 0; k < datasets::umd_categories().size(); ++k)
    if (datasets::category_attributes(static_cast<int>(k))[static_cast<size_t>(affordance - 1)] == 0)
      out.push_back(datasets::umd_categories()[k].name);
  return out;
}

// The object's grasp: its handle, else (a container, a bottle, a mouse) its wrap-grasp region.
int grasp_affordance(const TrueObject& o) {
  return o.has(kGrasp) ? kGrasp : kWrapGrasp;
}

// The "dissimilar" instance: the same geometry in colours and textures outside the generator's palette for the
// category (saturated, striped), so the detector sees an object unlike any it was trained on.
void recolour(sim::ToolModel& model, Rng& rng) {
  for (auto& part : model.parts) {
    const double hue = rng.uniform(0, 6);
    const int sector = static_cast<int>(hue);
    const double f = hue - sector;
    const double rgb[6][3] = {{1, f, 0}, {1 - f, 1, 0}, {0, 1, f}, {0, 1 - f, 1}, {f, 0, 1}, {1, 0, 1 - f}};
    part.material.albedo = sim::Vec3(rgb[sector][0], rgb[sector][1], rgb[sector][2]) * rng.uniform(0.35, 0.8);
    part.material.texture = sim::Texture::kStripes;
    part.material.texture_strength = rng.uniform(0.4, 0.8);
    part.material.texture_scale = rng.uniform(0.005, 0.015);
    part.material.texture_colour = sim::Vec3::Constant(rng.uniform(0.05, 0.9));
  }
}

Camera scene_camera(const sim::TabletopScene& scene, const Eigen::Isometry3d& world_from_base) {
  Camera camera;
  camera.intrinsics = scene.intrinsics;
  camera.base_from_camera = world_from_base.inverse() * scene.world_from_camera;
  return camera;
}

// The index among the true objects of the first of `category`, -1 when none.
int find_category(const std::vector<TrueObject>& objects, const std::string& category) {
  for (size_t k = 0; k < objects.size(); ++k)
    if (objects[k].category == category) return static_cast<int>(k);
  return -1;
}

// The true object (index into `objects`, -1: none) most of a detection's affordance pixels lie on.
int detection_object(const train::Prediction& prediction, int detection, int affordance, const cv::Mat& instance,
                     const std::vector<TrueObject>& objects) {
  double fraction = 0;
  const int value = detection_instance(prediction, detection, affordance, instance, &fraction);
  if (value == 0 || fraction < 0.5) return -1;
  for (size_t k = 0; k < objects.size(); ++k)
    if (objects[k].instance == value) return static_cast<int>(k);
  return -1;
}

// The TCP poses along a primitive's waypoints from `from` on, each segment in `steps` (translations interpolated;
// the primitives keep the orientation along a segment but for turns at a waypoint, taken at its end).
std::vector<Eigen::Isometry3d> swept_waypoints(const Primitive& primitive, size_t from, int steps = 8) {
  std::vector<Eigen::Isometry3d> out;
  for (size_t w = from; w < primitive.waypoints.size(); ++w) {
    const Eigen::Isometry3d& b = primitive.waypoints[w].base_from_tcp;
    if (w == from) {
      out.push_back(b);
      continue;
    }
    const Eigen::Isometry3d& a = primitive.waypoints[w - 1].base_from_tcp;
    for (int k = 1; k <= steps; ++k) {
      Eigen::Isometry3d t = b;
      t.translation() = a.translation() + (b.translation() - a.translation()) * (double(k) / steps);
      out.push_back(t);
    }
  }
  return out;
}

// The index of the primitive's first waypoint with that gripper event, or -1.
int event_waypoint(const Primitive& primitive, GripperEvent event) {
  for (size_t w = 0; w < primitive.waypoints.size(); ++w)
    if (primitive.waypoints[w].gripper == event) return static_cast<int>(w);
  return -1;
}

// What the simulated arm's log says happened to the true objects. Each hold starts at a closing of the gripper:
// there the grasp is checked against the true object; when it holds, the object follows the hand (its true pose
// composed with the hand's motion since the closing), otherwise it stays where it was and the hold is a failure.
struct Replay {
  std::vector<SweptSample> samples;
  std::vector<Eigen::Isometry3d> final_poses;                  // per true object
  std::map<int, std::vector<Eigen::Isometry3d>> held_poses;    // per true object, its poses while held
  std::vector<Check> grasps;                                   // per closing on an object, in order
};

// grasp_on: the affordance every grasp is judged on (0: the object's handle, else its wrap-grasp region).
Replay replay(const SimulatedArm& arm, const std::map<std::string, int>& object_of_name,
              const std::vector<TrueObject>& objects, const TrialOptions& options, Rng& noise, int grasp_on = 0) {
  Replay r;
  for (const auto& o : objects) r.final_poses.push_back(o.base_from_object);
  int held = -1;
  bool holding = false;
  Eigen::Isometry3d sim_at_grasp = Eigen::Isometry3d::Identity(), true_at_grasp = Eigen::Isometry3d::Identity();
  for (const ExecutedSample& s : arm.log()) {
    SweptSample out;
    out.base_from_tcp = s.base_from_tcp;
    out.closed = s.gripper == GripperState::closed;
    out.label = s.label;
    if (!s.held.empty() && !holding) {  // a closing on an object: does the true object come along?
      holding = true;
      const auto it = object_of_name.find(s.held);
      held = it == object_of_name.end() ? -1 : it->second;
      if (held >= 0) {
        const TrueObject& o = objects[static_cast<size_t>(held)];
        const Check g = check_grasp(o, grasp_on ? grasp_on : grasp_affordance(o), s.base_from_tcp, options.checks);
        r.grasps.push_back(g);
        sim_at_grasp = s.base_from_held;
        true_at_grasp = r.final_poses[static_cast<size_t>(held)];
        if (!g.ok) held = -1;  // the fingers close beside it, or it slips out: it stays
        if (held >= 0 && options.grasp_slip > 0) {
          // A slip along the handle in the hand (the TCP's x axis: along the fingers' pads).
          const Eigen::Vector3d slip = s.base_from_tcp.linear().col(0) * noise.normal(0, options.grasp_slip);
          true_at_grasp = Eigen::Translation3d(slip) * true_at_grasp;
        }
      }
    } else if (s.held.empty()) {
      holding = false;
      held = -1;
    }
    if (holding && held >= 0) {
      const Eigen::Isometry3d pose = s.base_from_held * sim_at_grasp.inverse() * true_at_grasp;
      r.final_poses[static_cast<size_t>(held)] = pose;
      r.held_poses[held].push_back(pose);
      out.held = held;
      out.base_from_held = pose;
    }
    r.samples.push_back(out);
  }
  return r;
}

// The trial's picture: the prediction over the frame with the chosen points, the arm's path projected, the stage
// reached; beside it the frame with the true regions outlined.
cv::Mat trial_picture(const sim::TabletopFrame& frame, const train::Prediction& prediction, const ActOutcome* outcome,
                      const Camera& camera, const std::vector<SweptSample>& samples, const TrialResult& r) {
  cv::Mat left = outcome ? render_act(frame.bgr, prediction, *outcome, camera)
                         : datasets::render_label_overlay(frame.bgr, prediction.label);
  std::vector<cv::Point> path;
  for (const auto& s : samples)
    if (auto uv = camera.project_from_base(s.base_from_tcp.translation()))
      path.emplace_back(static_cast<int>(uv->x()), static_cast<int>(uv->y()));
  if (path.size() >= 2) cv::polylines(left, path, false, {0, 255, 255}, 1, cv::LINE_AA);
  // The frame as the camera gave it, the true affordance regions outlined in the paper's colours.
  cv::Mat right = frame.bgr.clone();
  for (int a = 1; a <= kNumAffordances; ++a) {
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(frame.label == a, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    const auto& rgb = affctx::affordance_colours_rgb()[static_cast<size_t>(a)];
    cv::drawContours(right, contours, -1, cv::Scalar(rgb[2], rgb[1], rgb[0]), 1, cv::LINE_AA);
  }
  const std::vector<std::string> lines = {
      r.method + ": " + r.c.row + (r.c.similar.empty() ? "" : r.c.similar == "yes" ? " (similar)" : " (dissimilar)") +
          ", trial " + std::to_string(r.trial + 1),
      r.stage.empty() ? std::string("done") : "failed " + r.stage + ": " + r.failure};
  int y = 16;
  for (const auto& line : lines) {
    cv::putText(left, line, {6, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 3, cv::LINE_AA);
    cv::putText(left, line, {6, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {255, 255, 255}, 1, cv::LINE_AA);
    y += 16;
  }
  cv::putText(right, "frame, true regions", {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 3, cv::LINE_AA);
  cv::putText(right, "frame, true regions", {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {255, 255, 255}, 1, cv::LINE_AA);
  cv::Mat both;
  cv::hconcat(left, right, both);
  return both;
}

void fail(TrialResult& r, const std::string& stage, const std::string& kind, const std::string& message) {
  r.stage = stage;
  r.failure = kind;
  r.message = message;
  r.perception = stage != "perception";
  r.plan = r.perception && stage != "plan";
  r.act = false;
}

void succeed(TrialResult& r, const std::string& message) {
  r.stage.clear();
  r.failure.clear();
  r.message = message;
  r.perception = r.plan = r.act = true;
}

// Moves the objects between perception and execution (the pose jitter option).
void jitter(std::vector<TrueObject>& objects, const TrialOptions& options, Rng& noise) {
  if (options.pose_jitter <= 0 && options.yaw_jitter_deg <= 0) return;
  for (auto& o : objects) {
    const Eigen::Vector3d shift(noise.normal(0, options.pose_jitter), noise.normal(0, options.pose_jitter), 0);
    const double yaw = noise.normal(0, options.yaw_jitter_deg) * kPi / 180;
    const Eigen::Vector3d c = o.base_from_object.translation();
    o.base_from_object = Eigen::Translation3d(c + shift) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                         Eigen::Translation3d(-c) * o.base_from_object;
    if (o.prop) o.prop_target = Eigen::Translation3d(shift) * o.prop_target;
  }
}

// ---- the single tasks: seen, multiple, unseen, task --------------------------------------------------------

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
  // Plan: the geometry's targets.
  if (!outcome.ok) {
    fail(r, "plan", "geometry", outcome.message);
    return picture();
  }
  log["target"] = vec3_to_json(outcome.target);
  // Plan: the planned motion judged on the truth before any IK: the grasp where the fingers will close, the
  // release point, the tool's true region along its planned contacts. A wrong target is a wrong plan.
  const bool place = request.task == Task::kContain || request.task == Task::kSupport;
  const int grasp_on = first_affordance;  // a pick's or a tool task's grasp (unused by the places)
  const Primitive& planned = outcome.primitive;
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
  SimulatedArm arm(config.arm, config.arm.ready, place ? GripperState::closed : GripperState::open);
  std::map<std::string, int> object_of_name;
  for (size_t k = 0; k < objects.size(); ++k) object_of_name[objects[k].name] = static_cast<int>(k);
  if (place) {
    // The paper's small cuboid, held from above: its bottom centre `held_point` out along the approach.
    arm.attach("cuboid", arm.tcp_pose() * Eigen::Translation3d(config.act.held_point));
  } else {
    const TrueObject& t = objects[target];
    arm.grasp_on_close(t.name, t.base_from_object);
  }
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
  Check task;
  switch (request.task) {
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
  if (!task.ok) fail(r, "act", task.kind, task.message);
  else succeed(r, task.message);
  picture();
}

// Lets an object the arm released come to rest: lowered straight down until one of its surface points touches the
// table top or another object's surface (the points within 6 mm horizontally below it). No tilting: a knife laid
// across a bowl rests on its rim, level.
void settle(std::vector<TrueObject>& objects, size_t k) {
  std::vector<Eigen::Vector3d> points;
  for (int a = 1; a < static_cast<int>(objects[k].region_points.size()); ++a) {
    const auto region = objects[k].region(a);
    for (size_t i = 0; i < region.size(); i += 2) points.push_back(region[i]);
  }
  double drop = std::numeric_limits<double>::infinity();
  for (const auto& p : points) drop = std::min(drop, p.z());  // onto the table top, z = 0
  for (size_t j = 0; j < objects.size(); ++j) {
    if (j == k) continue;
    for (int a = 1; a < static_cast<int>(objects[j].region_points.size()); ++a)
      for (const auto& q : objects[j].region(a))
        for (const auto& p : points)
          if (q.z() <= p.z() + 0.002 && (q - p).head<2>().squaredNorm() < 0.006 * 0.006) drop = std::min(drop, p.z() - q.z());
  }
  if (std::isfinite(drop) && drop > 0) objects[k].base_from_object.pretranslate(Eigen::Vector3d(0, 0, -drop));
}

// ---- the compound tasks -------------------------------------------------------------------------------------

struct Phase {
  std::string goal;  // in the scene's category names, or ?variables
  // What the goal asks of the true scene: `object` (a category the goal names) in / on one of `places`
  // (categories), or one of `places` (the tools) scooped the beans.
  std::string verb;  // "in" | "on" | "scoop"
  std::string object;
  std::vector<std::string> places;
};

std::vector<Phase> compound_phases(const TrialCase& c, Rng& rng) {
  if (c.task == "bowl") {
    const std::string pick = rng.bernoulli(0.5) ? "knife" : "spoon";
    return {{"in " + pick + " bowl", "in", pick, {"bowl"}}};
  }
  if (c.task == "scoop") return {{"scoop beans", "scoop", "", {"trowel", "spoon"}}};
  // The class-aware detector knows the 17 UMD categories, not the plate: the goal asks for anything to support.
  if (c.task == "plate-bowl") return {{"on spoon ?s", "on", "spoon", {"plate"}}, {"in spoon bowl", "in", "spoon", {"bowl"}}};
  if (c.task == "two-containers")
    return {{"in spoon ?c", "in", "spoon", {"bowl", "pot"}}, {"in knife ?c", "in", "knife", {"bowl", "pot"}}};
  throw std::invalid_argument("trials: unknown compound task '" + c.task + "'");
}

// Whether the goal text names `word` (a whole word).
bool names(const std::string& goal, const std::string& word) {
  for (size_t at = goal.find(word); at != std::string::npos; at = goal.find(word, at + 1)) {
    const bool start = at == 0 || goal[at - 1] == ' ';
    const bool end = at + word.size() == goal.size() || goal[at + word.size()] == ' ' || goal[at + word.size()] == ',';
    if (start && end) return true;
  }
  return false;
}

// The true object (index into objects, -1: none) whose instance box (instance_boxes) overlaps the detection's by
// IoU >= 0.5, the best one: the detection criterion.
int box_object(const Box& box, const std::map<int, cv::Rect>& boxes, const std::vector<TrueObject>& objects) {
  int best = -1;
  float best_iou = 0.5f;
  for (size_t k = 0; k < objects.size(); ++k) {
    const auto found = boxes.find(objects[k].instance);
    if (found == boxes.end()) continue;
    const float iou = box_iou(box, corner_box(found->second));
    if (iou >= best_iou) {
      best_iou = iou;
      best = static_cast<int>(k);
    }
  }
  return best;
}

void run_compound(TrialResult& r, sim::TabletopScene scene, sim::TabletopFrame frame, const TrialMethod& method,
                  const TrialOptions& options, Rng& noise) {
  const ActConfig& config = options.config;
  const Camera camera = scene_camera(scene, config.act.world_from_base);
  Rng goal_rng(scene.seed ^ 0x60A1ull);
  const std::vector<Phase> phases = compound_phases(r.c, goal_rng);
  std::vector<TrueObject> objects = true_objects(scene, config.act.world_from_base);
  std::optional<KeptState> kept;
  // What the earlier phases truly did: (verb, object, place) as indices into `objects`.
  std::vector<std::tuple<std::string, int, int>> true_relations;
  std::map<std::string, int> earlier_truth;  // the last phase's names and the true objects they stood for
  std::vector<SweptSample> all_samples;
  train::Prediction prediction;
  nlohmann::json phase_logs = nlohmann::json::array();
  const auto picture = [&]() {
    if (options.pictures) r.picture = trial_picture(frame, prediction, nullptr, camera, all_samples, r);
    r.log["phases"] = phase_logs;
  };
  PlannerOptions planner;
  planner.search.max_seconds = 10;
  for (size_t ph = 0; ph < phases.size(); ++ph) {
    const Phase& phase = phases[ph];
    nlohmann::json plog = {{"goal", phase.goal}};
    const std::string at = phases.size() > 1 ? "phase " + std::to_string(ph + 1) + ": " : "";
    if (ph > 0) {
      // The scene as the last phase left it: the moved objects where the arm let go of them, seen anew.
      for (auto& o : scene.objects)
        for (const auto& t : objects)
          if (t.name == o.name) o.world_from_object = config.act.world_from_base * t.base_from_object;
      frame = sim::render_tabletop(scene);
    }
    // Perception: the affordance detections, their classes, their geometry.
    std::vector<std::string> categories;
    prediction = method.truth() ? truth_prediction(scene, frame, &categories) : method.predict(frame.bgr, frame.depth);
    if (!method.truth()) {
      categories.assign(prediction.objects.size(), "");
      if (method.classes) {
        const std::vector<ClassDetection> classes = method.classes(frame.bgr, frame.depth);
        std::vector<Box> boxes;
        for (const auto& o : prediction.objects) boxes.push_back(o.box);
        const Association association = associate(boxes, classes);
        for (size_t i = 0; i < prediction.objects.size(); ++i)
          if (association.class_of_object[i] >= 0) categories[i] = classes[association.class_of_object[i]].category;
      }
    }
    std::map<int, ObjectGeometry> geometry;
    std::vector<std::optional<Eigen::Vector3d>> positions;
    std::vector<int> truth_of_detection;
    const std::map<int, cv::Rect> boxes = instance_boxes(frame.instance);
    // The frame's planes once; each detection's support is chosen from them.
    const datasets::PlaneCandidates planes =
        frame_planes(frame.depth, camera.resized(frame.depth.cols, frame.depth.rows), &prediction.support_planes);
    for (size_t i = 0; i < prediction.objects.size(); ++i) {
      const ObjectGeometry g =
          detection_geometry(prediction, static_cast<int>(i), frame.depth, camera, config.act.geometry, &planes);
      positions.push_back(g.object_points > 0 ? std::optional<Eigen::Vector3d>(g.object_centroid) : std::nullopt);
      geometry.emplace(static_cast<int>(i), g);
      // The object it is: the box's (IoU >= 0.5), else the one most of its labelled pixels lie on.
      int k = box_object(prediction.objects[i].box, boxes, objects);
      if (k < 0) k = detection_object(prediction, static_cast<int>(i), -1, frame.instance, objects);
      truth_of_detection.push_back(k);
    }
    SymbolicScene symbolic = scene_from_prediction(prediction, categories, positions);
    for (const auto& o : objects)
      if (o.prop) add_prop(symbolic, o.category, o.prop_target);
    if (kept) {
      MergeResult merged = merge_kept_state(symbolic, *kept, {});
      plog["state_keeper"] = merged.report;
      symbolic = std::move(merged.scene);
    }
    // The names the planner knows, and the true object each stands for (a kept object: the one its name stood
    // for in the phase before).
    std::map<std::string, int> truth_of_name;
    for (const auto& o : symbolic.objects) {
      if (o.detection >= 0) truth_of_name[o.name] = truth_of_detection[static_cast<size_t>(o.detection)];
      else if (earlier_truth.count(o.name)) truth_of_name[o.name] = earlier_truth[o.name];
    }
    earlier_truth = truth_of_name;
    plog["objects"] = nlohmann::json::object();
    for (const auto& [name, k] : truth_of_name) plog["objects"][name] = k >= 0 ? objects[k].name : "";
    // Perception holds when the goal's objects are named and are what they are called, and the affordances the
    // goal needs were found on the right objects: a grasp on the object to move, contain / support on one of the
    // places, scoop on one of the tools.
    std::string goal;
    try {
      goal = goal_to_pddl(phase.goal, symbolic);
    } catch (const std::invalid_argument& e) {
      phase_logs.push_back(plog);
      fail(r, "perception", "not-named", at + e.what());
      return picture();
    }
    const auto truth_of = [&](const std::string& name) {
      const auto it = truth_of_name.find(name);
      return it == truth_of_name.end() ? -1 : it->second;
    };
    const auto category_of = [&](int k) { return k >= 0 ? objects[static_cast<size_t>(k)].category : std::string(); };
    std::string wrong;
    for (const auto& o : symbolic.objects)
      if (names(phase.goal, o.name) && category_of(truth_of(o.name)) != o.name)
        wrong = "'" + o.name + "' is " + (truth_of(o.name) >= 0 ? objects[truth_of(o.name)].name : std::string("no object"));
    if (!wrong.empty()) {
      phase_logs.push_back(plog);
      fail(r, "perception", "wrong-object", at + wrong);
      return picture();
    }
    const int needed = phase.verb == "in" ? kContain : phase.verb == "on" ? kSupport : kScoop;
    bool found = false, graspable = phase.object.empty();
    for (const auto& o : symbolic.objects) {
      const std::string truly = category_of(truth_of(o.name));
      if (o.has(needed) && std::count(phase.places.begin(), phase.places.end(), truly)) found = true;
      if (o.name == phase.object && (o.has(kGrasp) || o.has(kWrapGrasp))) graspable = true;
    }
    if (!found || !graspable) {
      phase_logs.push_back(plog);
      fail(r, "perception", "no-detection",
           at + (!graspable ? "'" + phase.object + "' has no grasp"
                            : "no detection on a true " + phase.places.front() + " has " +
                                  affctx::affordance_names()[static_cast<size_t>(needed)]));
      return picture();
    }
    // Plan: the planner, then the plan replayed on the true scene (the same names, the true affordances).
    const pddl::Problem problem = pddl::parse_problem(problem_pddl(symbolic, goal), affordance_domain(), "trial");
    const PlanningResult planned = plan_problem(affordance_domain(), problem, "", "", planner);
    if (planned.search.status != pddl::SearchStatus::kSolved) {
      phase_logs.push_back(plog);
      fail(r, "plan", "planner", at + pddl::status_name(planned.search.status) + " " + planned.search.message);
      return picture();
    }
    plog["plan"] = nlohmann::json::array();
    for (const auto& s : planned.search.plan.steps) plog["plan"].push_back(s.text());
    // The true scene under the same names: each named object's true affordances, and where the earlier phases
    // truly put things (not what the state keeper believes).
    SymbolicScene true_symbolic = symbolic;
    std::map<int, std::string> name_of_truth;
    for (auto& o : true_symbolic.objects) {
      const auto it = truth_of_name.find(o.name);
      if (it == truth_of_name.end() || it->second < 0) {  // a detection of no object: nothing to grasp or fill
        o.affordances.fill(false);
        continue;
      }
      name_of_truth.emplace(it->second, o.name);
      for (int a = 1; a <= kNumAffordances; ++a)
        o.affordances[static_cast<size_t>(a - 1)] = objects[static_cast<size_t>(it->second)].has(a);
    }
    true_symbolic.relations.clear();
    for (const auto& [verb, object, place] : true_relations)
      if (name_of_truth.count(object) && name_of_truth.count(place))
        true_symbolic.relations.push_back({verb, {name_of_truth[object], name_of_truth[place]}});
    const pddl::Problem true_problem =
        pddl::parse_problem(problem_pddl(true_symbolic, goal), affordance_domain(), "trial-truth");
    const pddl::Validation valid = pddl::validate(affordance_domain(), true_problem, planned.search.plan);
    if (!valid.valid) {
      phase_logs.push_back(plog);
      fail(r, "plan", "wrong-plan", at + "the plan fails on the true scene: " + valid.reason);
      return picture();
    }
    // Act: the plan on the simulated arm.
    jitter(objects, options, noise);
    SimulatedArm arm(config.arm, config.arm.ready);
    const PlanExecution run = execute_plan(planned.search.plan, symbolic, geometry, config, config.arm.ready, &arm);
    Replay rp = replay(arm, truth_of_name, objects, options, noise);
    all_samples.insert(all_samples.end(), rp.samples.begin(), rp.samples.end());
    phase_logs.push_back(plog);
    // The plan's motions judged on the truth before they run: each object's first grasp where the fingers will
    // close (from where it stood before the plan), and each tool's true region along its planned use, carried at
    // that grasp. A grasp off the true handle or a tool use that misses is a wrong plan.
    std::set<std::string> checked;
    std::map<std::string, Eigen::Isometry3d> tcp_from_tool;  // per picked name, the true object in the hand
    for (const StepExecution& step : run.steps) {
      const std::string& verb = step.step.action;
      if (step.step.args.empty()) continue;
      const auto it = truth_of_name.find(step.step.args[0]);
      if (it == truth_of_name.end() || it->second < 0) continue;
      const TrueObject& o = objects[static_cast<size_t>(it->second)];
      Check check;
      check.ok = true;
      if (verb == "pick" || verb == "pick-from" || verb == "pick-off") {
        const int close = event_waypoint(step.primitive, GripperEvent::close);
        if (close < 0 || !checked.insert(step.step.args[0]).second) continue;
        const Eigen::Isometry3d& grasp = step.primitive.waypoints[static_cast<size_t>(close)].base_from_tcp;
        check = check_grasp(o, grasp_affordance(o), grasp, options.checks);
        tcp_from_tool[step.step.args[0]] = grasp.inverse() * o.base_from_object;
      } else if (verb == "pound-with" || verb == "cut-with" || verb == "scoop-with") {
        // (scoop-with T P): the tool, then the prop.
        const int prop = find_category(objects, verb == "pound-with" ? "peg" : verb == "cut-with" ? "string" : "beans");
        if (prop < 0 || !tcp_from_tool.count(step.step.args[0])) continue;
        std::vector<Eigen::Isometry3d> poses;
        for (const auto& tcp : swept_waypoints(step.primitive, 0)) poses.push_back(tcp * tcp_from_tool[step.step.args[0]]);
        const int use = verb == "pound-with" ? kPound : verb == "cut-with" ? kCut : kScoop;
        check = check_tool_use(o, use, poses, objects[static_cast<size_t>(prop)], options.checks);
      }
      if (!check.ok) {
        fail(r, "plan", check.kind, at + "planned " + step.step.text() + ": " + check.message);
        return picture();
      }
    }
    if (!run.ok) {
      const bool ik = !run.steps.empty() && run.steps.back().stage == "plan";
      fail(r, run.steps.empty() || run.steps.back().stage == "geometry" ? "plan" : "act",
           run.steps.empty() || run.steps.back().stage == "geometry" ? "geometry" : ik ? "ik" : "joint-limit",
           at + run.message);
      return picture();
    }
    for (const Check& g : rp.grasps)
      if (!g.ok) {
        fail(r, "act", g.kind, at + g.message);
        return picture();
      }
    // What the plan names it may touch, and the props.
    std::vector<int> touched;
    for (size_t k = 0; k < objects.size(); ++k)
      if (objects[k].prop) touched.push_back(static_cast<int>(k));
    for (const auto& step : planned.search.plan.steps)
      for (const auto& a : step.args)
        if (truth_of_name.count(a) && truth_of_name[a] >= 0) touched.push_back(truth_of_name[a]);
    // And whatever the fingers reach for, whichever detection the plan called it.
    for (const StepExecution& step : run.steps) {
      const int close = event_waypoint(step.primitive, GripperEvent::close);
      if (close < 0) continue;
      const Eigen::Vector3d p = step.primitive.waypoints[static_cast<size_t>(close)].base_from_tcp.translation();
      for (size_t k = 0; k < objects.size(); ++k)
        if (objects[k].box().exteriorDistance(p) < 0.01) touched.push_back(static_cast<int>(k));
    }
    const Check collision = check_collisions(rp.samples, objects, touched, options.checks);
    if (!collision.ok) {
      fail(r, "act", collision.kind, at + collision.message);
      return picture();
    }
    for (size_t k = 0; k < objects.size(); ++k) objects[k].base_from_object = rp.final_poses[k];
    const std::map<int, std::vector<Eigen::Isometry3d>> carried = rp.held_poses;
    // The goal on the truth.
    Check task;
    if (phase.verb == "scoop") {
      const int beans = find_category(objects, "beans");
      task.kind = "scoop-missed";
      task.message = "no tool was used on the beans";
      for (const auto& [k, poses] : rp.held_poses)
        if (objects[static_cast<size_t>(k)].has(kScoop)) {
          task = check_tool_use(objects[static_cast<size_t>(k)], kScoop, poses,
                                objects[static_cast<size_t>(beans)], options.checks);
          if (task.ok) break;
        }
    } else {
      const int object = find_category(objects, phase.object);
      const int affordance = phase.verb == "in" ? kContain : kSupport;
      task.kind = "place-off-region";
      for (const auto& place : phase.places) {
        const int p = find_category(objects, place);
        if (p < 0 || object < 0) continue;
        const TrueObject& held = objects[static_cast<size_t>(object)];
        const Eigen::AlignedBox3d b = held.box();
        const Eigen::Vector3d bottom(b.center().x(), b.center().y(), b.min().z());
        task = check_place(objects[static_cast<size_t>(p)], affordance, bottom, b.center(), options.checks);
        if (task.ok) {
          true_relations.emplace_back(phase.verb, object, p);
          break;
        }
      }
    }
    if (!task.ok) {
      fail(r, "act", task.kind, at + task.message);
      return picture();
    }
    // What the arm let go of comes to rest before the next look.
    for (const auto& [k, poses] : carried) settle(objects, static_cast<size_t>(k));
    kept = keep_state(symbolic, planned.validation.final_state, run.moved);
  }
  succeed(r, "every phase's goal holds on the true scene");
  picture();
}

}  // namespace

std::string TrialCase::id() const {
  return scenario + "/" + row + (similar.empty() ? "" : similar == "yes" ? "/similar" : "/dissimilar");
}

const std::vector<std::string>& scenario_names() {
  static const std::vector<std::string> names = {"seen", "multiple", "unseen", "task", "pddl"};
  return names;
}

std::vector<TrialCase> trial_cases(const std::string& scenario) {
  if (scenario == "all") {
    std::vector<TrialCase> all;
    for (const auto& s : scenario_names()) {
      const auto cases = trial_cases(s);
      all.insert(all.end(), cases.begin(), cases.end());
    }
    return all;
  }
  struct Row { const char* row; const char* affordance; const char* object; const char* task; };
  const std::vector<Row> six = {{"knife", "grasp", "knife", "grasp"},     {"spoon", "grasp", "spoon", "grasp"},
                                {"mug", "contain", "mug", "contain"},     {"cup", "contain", "cup", "contain"},
                                {"turner", "support", "turner", "support"}, {"shovel", "support", "shovel", "support"}};
  std::vector<TrialCase> out;
  if (scenario == "seen") {
    for (const char* similar : {"yes", "no"})
      for (const Row& r : six) out.push_back({"seen", r.row, similar, r.affordance, r.object, r.task, ""});
  } else if (scenario == "multiple") {
    for (const Row& r : six) out.push_back({"multiple", r.row, "", r.affordance, r.object, r.task, ""});
  } else if (scenario == "unseen") {
    // The paper's unseen rows; its "plate" is a contain row, ours carries support (a flat plate), so it is
    // asked to support.
    const std::vector<Row> rows = {{"screwdriver", "grasp", "screwdriver", "grasp"},
                                   {"juice bottle", "grasp", "bottle", "wrap-grasp"},
                                   {"mouse", "grasp", "computer_mouse", "wrap-grasp"},
                                   {"plate", "contain", "plate", "support"},
                                   {"jar", "contain", "jar", "contain"},
                                   {"can", "contain", "can", "contain"},
                                   {"griddle turner", "support", "griddle_turner", "support"},
                                   {"grill spatula", "support", "grill_spatula", "support"},
                                   {"pie server", "support", "pie_server", "support"}};
    for (const Row& r : rows) out.push_back({"unseen", r.row, "", r.affordance, r.object, r.task, ""});
  } else if (scenario == "task") {
    out.push_back({"task", "hammer", "", "grasp+pound", "hammer", "pound", "peg"});
    out.push_back({"task", "tenderizer", "", "grasp+pound", "tenderizer", "pound", "peg"});
    out.push_back({"task", "knife", "", "grasp+cut", "knife", "cut", "string"});
    out.push_back({"task", "letter opener", "", "grasp+cut", "letter_opener", "cut", "string"});
  } else if (scenario == "pddl") {
    out.push_back({"pddl", "pick knife or spoon into bowl", "", "grasp+contain", "", "bowl", ""});
    out.push_back({"pddl", "select trowel or spoon to scoop beans", "", "grasp+scoop+contain", "", "scoop", "beans"});
    out.push_back({"pddl", "grasp spoon to plate then move to bowl", "", "grasp+contain", "", "plate-bowl", ""});
    out.push_back({"pddl", "place objects into empty containers", "", "grasp+contain", "", "two-containers", ""});
  } else {
    throw std::invalid_argument("trials: unknown scenario '" + scenario + "' (seen, multiple, unseen, task, pddl, all)");
  }
  return out;
}

sim::TabletopScene trial_scene(const TrialCase& c, int trial, uint64_t seed) {
  const uint64_t s = scene_seed(c, trial, seed);
  // A crowded draw can fail to place everything: then the next seed in turn, distractors drawn anew (the scene is
  // still a function of the case, the trial and the seed).
  for (int attempt = 0;; ++attempt) {
    Rng rng(s + static_cast<uint64_t>(attempt));
    sim::TabletopSpec spec;
    spec.camera.elevation_deg = kDefaultElevationDeg;
    spec.camera.distance_m = kDefaultDistance;
    spec.table_half_size = {0.13, 0.22};  // within the arm's comfortable reach from the base 0.5 m behind the centre
    std::vector<std::string> names;
    if (c.scenario == "pddl") {
      if (c.task == "bowl") names = {"knife", "spoon", "bowl"};
      else if (c.task == "scoop") names = {"trowel", "spoon"};
      else if (c.task == "plate-bowl") names = {"spoon", "plate", "bowl"};
      else names = {"spoon", "knife", "bowl", "pot"};
    } else {
      names = {c.object};
      if (c.scenario == "multiple") {
        std::vector<std::string> pool = categories_without(affctx::affordance_id(c.task));
        for (int k = 0; k < 2 && !pool.empty(); ++k) {
          const size_t pick = static_cast<size_t>(rng.uniform_int(0, static_cast<int64_t>(pool.size()) - 1));
          names.push_back(pool[pick]);
          pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(pick));
        }
      }
    }
    if (names.size() > 1) {
      // Several objects stand apart (6 cm between footprints), so that the Franka hand (20 cm wide) can mostly
      // reach between them.
      spec.table_half_size = {0.25, 0.4};
      spec.margin_m = 0.06;
    }
    for (const auto& n : names) spec.objects.push_back({n, std::nullopt});
    if (!c.prop.empty()) spec.props.push_back({c.prop, std::nullopt});
    try {
      sim::TabletopScene scene = sim::make_tabletop(spec, s + static_cast<uint64_t>(attempt));
      if (c.similar == "no") recolour(scene.objects.front().model, rng);
      return scene;
    } catch (const std::runtime_error&) {
      if (attempt == 50) throw;
    }
  }
}

TrialResult run_trial(const TrialCase& c, int trial, const sim::TabletopScene& scene, const sim::TabletopFrame& frame,
                      const TrialMethod& method, const TrialOptions& options) {
  const auto t0 = Clock::now();
  TrialResult r;
  r.c = c;
  r.method = method.name;
  r.trial = trial;
  Rng noise(scene.seed ^ 0x5EEDull);
  r.log = {{"format", "affctx-trial-1"}, {"scenario", c.scenario}, {"row", c.row},      {"similar", c.similar},
           {"object", c.object},         {"task", c.task},         {"method", method.name}, {"trial", trial},
           {"scene_seed", scene.seed}};
  if (c.scenario == "pddl") run_compound(r, scene, frame, method, options, noise);
  else run_single(r, scene, frame, method, options, noise);
  r.seconds = seconds_since(t0);
  r.log["perception"] = r.perception;
  r.log["plan"] = r.plan;
  r.log["act"] = r.act;
  r.log["failed_stage"] = r.stage;
  r.log["failure"] = r.failure;
  r.log["message"] = r.message;
  r.log["seconds"] = r.seconds;
  return r;
}

}  // namespace affctx::arm
