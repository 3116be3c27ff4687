// The compound tasks (pddl): each phase looks at the table, names the detections with the class-aware detector,
// plans the goal through the state keeper and runs the plan on the simulated arm (planning/pipeline.h); between
// those steps, each is judged on the scene's truth: the names, the plan on the true scene, the planned motions, the
// executed ones and the goal.
#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "planning/pipeline.h"
#include "trials/trial_run.h"

namespace affctx::arm::trial_run {
namespace {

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

// What a compound trial carries from phase to phase.
struct CompoundTrial {
  const TrialMethod& method;
  const TrialOptions& options;
  const ActConfig& config;
  sim::TabletopScene scene;
  sim::TabletopFrame frame;
  Camera camera;
  std::vector<TrueObject> objects;
  std::optional<KeptState> kept;
  // What the earlier phases truly did: (verb, object, place) as indices into `objects`.
  std::vector<std::tuple<std::string, int, int>> true_relations;
  std::map<std::string, int> earlier_truth;  // the last phase's names and the true objects they stood for
  std::vector<SweptSample> all_samples;
  train::Prediction prediction;
  PlannerOptions planner;
};

// A phase's look at the table: the scene as the planner knows it, the geometry its plan runs on, and the true
// object (index into the trial's objects, -1: none) each name stands for.
struct PhaseView {
  SymbolicScene symbolic;
  FrameGeometry geometry;
  std::map<std::string, int> truth_of_name;
};

// The scene as the last phase left it: the moved objects where the arm let go of them, seen anew.
void look_again(CompoundTrial& t) {
  for (auto& o : t.scene.objects)
    for (const auto& truth : t.objects)
      if (truth.name == o.name) o.world_from_object = t.config.act.world_from_base * truth.base_from_object;
  t.frame = sim::render_tabletop(t.scene);
}

// Perception: the affordance detections, their classes, their geometry, the scene merged with the kept state; and
// the true object each detection and each name is.
PhaseView look(CompoundTrial& t, nlohmann::json& plog) {
  std::vector<std::string> categories;
  t.prediction = t.method.truth() ? truth_prediction(t.scene, t.frame, &categories)
                                  : t.method.predict(t.frame.bgr, t.frame.depth);
  if (!t.method.truth()) {
    categories.assign(t.prediction.objects.size(), "");
    if (t.method.classes) categories = name_detections(t.prediction, t.method.classes(t.frame.bgr, t.frame.depth)).categories;
  }
  PhaseView view;
  view.geometry = frame_geometry(t.prediction, t.frame.depth, t.camera, t.config.act.geometry);
  // The object each detection is: the box's (IoU >= 0.5), else the one most of its labelled pixels lie on.
  std::vector<int> truth_of_detection;
  const std::map<int, cv::Rect> boxes = instance_boxes(t.frame.instance);
  for (size_t i = 0; i < t.prediction.objects.size(); ++i) {
    int k = box_object(t.prediction.objects[i].box, boxes, t.objects);
    if (k < 0) k = detection_object(t.prediction, static_cast<int>(i), -1, t.frame.instance, t.objects);
    truth_of_detection.push_back(k);
  }
  std::vector<PropAt> props;
  for (const auto& o : t.objects)
    if (o.prop) props.push_back({o.category, o.prop_target});
  MergeResult merged = frame_scene(t.prediction, categories, view.geometry.positions, props, t.kept);
  if (t.kept) plog["state_keeper"] = merged.report;
  view.symbolic = std::move(merged.scene);
  // The names the planner knows, and the true object each stands for (a kept object: the one its name stood
  // for in the phase before).
  for (const auto& o : view.symbolic.objects) {
    if (o.detection >= 0) view.truth_of_name[o.name] = truth_of_detection[static_cast<size_t>(o.detection)];
    else if (t.earlier_truth.count(o.name)) view.truth_of_name[o.name] = t.earlier_truth[o.name];
  }
  t.earlier_truth = view.truth_of_name;
  plog["objects"] = nlohmann::json::object();
  for (const auto& [name, k] : view.truth_of_name) plog["objects"][name] = k >= 0 ? t.objects[k].name : "";
  return view;
}

// Perception holds when the goal's objects are named and are what they are called (the goal's PDDL was made of
// the names), and the affordances the goal needs were found on the right objects: a grasp on the object to move,
// contain / support on one of the places, scoop on one of the tools. Else the failure's kind and message.
std::optional<std::pair<std::string, std::string>> perception_failure(const Phase& phase, const PhaseView& view,
                                                                      const std::vector<TrueObject>& objects) {
  const auto truth_of = [&](const std::string& name) {
    const auto it = view.truth_of_name.find(name);
    return it == view.truth_of_name.end() ? -1 : it->second;
  };
  const auto category_of = [&](int k) { return k >= 0 ? objects[static_cast<size_t>(k)].category : std::string(); };
  std::string wrong;
  for (const auto& o : view.symbolic.objects)
    if (names(phase.goal, o.name) && category_of(truth_of(o.name)) != o.name)
      wrong = "'" + o.name + "' is " + (truth_of(o.name) >= 0 ? objects[truth_of(o.name)].name : std::string("no object"));
  if (!wrong.empty()) return std::make_pair(std::string("wrong-object"), wrong);
  const int needed = phase.verb == "in" ? kContain : phase.verb == "on" ? kSupport : kScoop;
  bool found = false, graspable = phase.object.empty();
  for (const auto& o : view.symbolic.objects) {
    const std::string truly = category_of(truth_of(o.name));
    if (o.has(needed) && std::count(phase.places.begin(), phase.places.end(), truly)) found = true;
    if (o.name == phase.object && (o.has(kGrasp) || o.has(kWrapGrasp))) graspable = true;
  }
  if (!found || !graspable)
    return std::make_pair(std::string("no-detection"),
                          !graspable ? "'" + phase.object + "' has no grasp"
                                     : "no detection on a true " + phase.places.front() + " has " +
                                           affctx::affordance_names()[static_cast<size_t>(needed)]);
  return std::nullopt;
}

// The plan replayed on the true scene under the same names: each named object's true affordances, and where the
// earlier phases truly put things (not what the state keeper believes). The validator's verdict.
pddl::Validation validate_on_truth(const CompoundTrial& t, const PhaseView& view, const std::string& goal,
                                   const pddl::Plan& plan) {
  SymbolicScene true_symbolic = view.symbolic;
  std::map<int, std::string> name_of_truth;
  for (auto& o : true_symbolic.objects) {
    const auto it = view.truth_of_name.find(o.name);
    if (it == view.truth_of_name.end() || it->second < 0) {  // a detection of no object: nothing to grasp or fill
      o.affordances.fill(false);
      continue;
    }
    name_of_truth.emplace(it->second, o.name);
    for (int a = 1; a <= kNumAffordances; ++a)
      o.affordances[static_cast<size_t>(a - 1)] = t.objects[static_cast<size_t>(it->second)].has(a);
  }
  true_symbolic.relations.clear();
  for (const auto& [verb, object, place] : t.true_relations)
    if (name_of_truth.count(object) && name_of_truth.count(place))
      true_symbolic.relations.push_back({verb, {name_of_truth[object], name_of_truth[place]}});
  return pddl::validate(affordance_domain(), task_problem(true_symbolic, goal, "trial-truth").problem, plan);
}

// The plan's motions judged on the truth before they run: each object's first grasp where the fingers will
// close (from where it stood before the plan), and each tool's true region along its planned use, carried at
// that grasp. A grasp off the true handle or a tool use that misses is a wrong plan: the first such check, its
// message naming the step.
Check check_planned_motions(const PlanExecution& run, const std::map<std::string, int>& truth_of_name,
                            const std::vector<TrueObject>& objects, const TrialOptions& options) {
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
      check.message = "planned " + step.step.text() + ": " + check.message;
      return check;
    }
  }
  Check ok;
  ok.ok = true;
  return ok;
}

// What the arm may touch: what the plan names, the props, and whatever the fingers reach for, whichever detection
// the plan called it.
std::vector<int> touched_objects(const std::vector<TrueObject>& objects, const pddl::Plan& plan,
                                 const PlanExecution& run, const std::map<std::string, int>& truth_of_name) {
  std::vector<int> touched;
  for (size_t k = 0; k < objects.size(); ++k)
    if (objects[k].prop) touched.push_back(static_cast<int>(k));
  for (const auto& step : plan.steps)
    for (const auto& a : step.args)
      if (truth_of_name.count(a) && truth_of_name.at(a) >= 0) touched.push_back(truth_of_name.at(a));
  for (const StepExecution& step : run.steps) {
    const int close = event_waypoint(step.primitive, GripperEvent::close);
    if (close < 0) continue;
    const Eigen::Vector3d p = step.primitive.waypoints[static_cast<size_t>(close)].base_from_tcp.translation();
    for (size_t k = 0; k < objects.size(); ++k)
      if (objects[k].box().exteriorDistance(p) < 0.01) touched.push_back(static_cast<int>(k));
  }
  return touched;
}

// The goal on the truth, the objects where the arm left them: the beans scooped by a tool that scoops, or the
// object in / on one of the places (then recorded in true_relations).
Check check_goal_on_truth(const Phase& phase, CompoundTrial& t, const Replay& rp) {
  const std::vector<TrueObject>& objects = t.objects;
  Check task;
  if (phase.verb == "scoop") {
    const int beans = find_category(objects, "beans");
    task.kind = "scoop-missed";
    task.message = "no tool was used on the beans";
    for (const auto& [k, poses] : rp.held_poses)
      if (objects[static_cast<size_t>(k)].has(kScoop)) {
        task = check_tool_use(objects[static_cast<size_t>(k)], kScoop, poses,
                              objects[static_cast<size_t>(beans)], t.options.checks);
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
      task = check_place(objects[static_cast<size_t>(p)], affordance, bottom, b.center(), t.options.checks);
      if (task.ok) {
        t.true_relations.emplace_back(phase.verb, object, p);
        break;
      }
    }
  }
  return task;
}

// One phase: look, name, plan, run, each judged on the truth. False when the trial failed (r says where).
bool run_phase(TrialResult& r, CompoundTrial& t, const Phase& phase, const std::string& at, nlohmann::json& plog,
               Rng& noise) {
  const PhaseView view = look(t, plog);
  // Perception: the goal's objects named, what they are called, with the affordances the goal needs.
  std::string goal;
  try {
    goal = goal_to_pddl(phase.goal, view.symbolic);
  } catch (const std::invalid_argument& e) {
    fail(r, "perception", "not-named", at + e.what());
    return false;
  }
  if (const auto failure = perception_failure(phase, view, t.objects)) {
    fail(r, "perception", failure->first, at + failure->second);
    return false;
  }
  // Plan: the planner, then the plan replayed on the true scene (the same names, the true affordances).
  const TaskProblem task = task_problem(view.symbolic, goal, "trial");
  const PlanningResult planned = plan_task(task, t.planner);
  if (planned.search.status != pddl::SearchStatus::kSolved) {
    fail(r, "plan", "planner", at + pddl::status_name(planned.search.status) + " " + planned.search.message);
    return false;
  }
  plog["plan"] = nlohmann::json::array();
  for (const auto& s : planned.search.plan.steps) plog["plan"].push_back(s.text());
  const pddl::Validation valid = validate_on_truth(t, view, goal, planned.search.plan);
  if (!valid.valid) {
    fail(r, "plan", "wrong-plan", at + "the plan fails on the true scene: " + valid.reason);
    return false;
  }
  // Act: the plan on the simulated arm.
  jitter(t.objects, t.options, noise);
  SimulatedArm arm(t.config.arm, t.config.arm.ready);
  const PlanExecution run = execute_task_plan(planned.search.plan, view.symbolic, view.geometry, t.config, &arm);
  Replay rp = replay(arm, view.truth_of_name, t.objects, t.options, noise);
  t.all_samples.insert(t.all_samples.end(), rp.samples.begin(), rp.samples.end());
  const Check motions = check_planned_motions(run, view.truth_of_name, t.objects, t.options);
  if (!motions.ok) {
    fail(r, "plan", motions.kind, at + motions.message);
    return false;
  }
  if (!run.ok) {
    const bool ik = !run.steps.empty() && run.steps.back().stage == "plan";
    fail(r, run.steps.empty() || run.steps.back().stage == "geometry" ? "plan" : "act",
         run.steps.empty() || run.steps.back().stage == "geometry" ? "geometry" : ik ? "ik" : "joint-limit",
         at + run.message);
    return false;
  }
  for (const Check& g : rp.grasps)
    if (!g.ok) {
      fail(r, "act", g.kind, at + g.message);
      return false;
    }
  const Check collision = check_collisions(
      rp.samples, t.objects, touched_objects(t.objects, planned.search.plan, run, view.truth_of_name), t.options.checks);
  if (!collision.ok) {
    fail(r, "act", collision.kind, at + collision.message);
    return false;
  }
  for (size_t k = 0; k < t.objects.size(); ++k) t.objects[k].base_from_object = rp.final_poses[k];
  const Check reached = check_goal_on_truth(phase, t, rp);
  if (!reached.ok) {
    fail(r, "act", reached.kind, at + reached.message);
    return false;
  }
  // What the arm let go of comes to rest before the next look.
  for (const auto& [k, poses] : rp.held_poses) settle(t.objects, static_cast<size_t>(k));
  t.kept = keep_executed_state(view.symbolic, task, planned, &run).kept;
  return true;
}

}  // namespace

void run_compound(TrialResult& r, sim::TabletopScene scene, sim::TabletopFrame frame, const TrialMethod& method,
                  const TrialOptions& options, Rng& noise) {
  const ActConfig& config = options.config;
  CompoundTrial t{method, options, config, std::move(scene), std::move(frame), {}, {}, {}, {}, {}, {}, {}, {}};
  t.camera = scene_camera(t.scene, config.act.world_from_base);
  Rng goal_rng(t.scene.seed ^ 0x60A1ull);
  const std::vector<Phase> phases = compound_phases(r.c, goal_rng);
  t.objects = true_objects(t.scene, config.act.world_from_base);
  t.planner.search.max_seconds = 10;
  nlohmann::json phase_logs = nlohmann::json::array();
  const auto picture = [&]() {
    if (options.pictures) r.picture = trial_picture(t.frame, t.prediction, nullptr, t.camera, t.all_samples, r);
    r.log["phases"] = phase_logs;
  };
  for (size_t ph = 0; ph < phases.size(); ++ph) {
    nlohmann::json plog = {{"goal", phases[ph].goal}};
    const std::string at = phases.size() > 1 ? "phase " + std::to_string(ph + 1) + ": " : "";
    if (ph > 0) look_again(t);
    const bool done = run_phase(r, t, phases[ph], at, plog, noise);
    phase_logs.push_back(plog);  // what the phase logged, whether it held or not
    if (!done) return picture();
  }
  succeed(r, "every phase's goal holds on the true scene");
  picture();
}

}  // namespace affctx::arm::trial_run
