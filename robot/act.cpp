#include "robot/act.h"

#include <chrono>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "datasets/label_overlay.h"
#include "core/pose.h"
#include "core/yaml_fields.h"

namespace affctx::arm {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The act section's keys as a reader finds them in the file: "act.<key>".
double read_number(const std::string& file, const YAML::Node& node, const std::string& key, double lo, double hi) {
  return yaml_fields::number_in(node, file, "act." + key, lo, hi);
}

Eigen::Vector3d read_vector(const std::string& file, const YAML::Node& node, const std::string& key) {
  const Eigen::Vector3d v = yaml_fields::vector3(node, file, "act." + key);
  for (int i = 0; i < 3; ++i)
    if (std::abs(v[i]) > 100) yaml_fields::fail(file, "act." + key, node, "is more than 100 m from the origin");
  return v;
}

ActOptions parse_act(const YAML::Node& node, const std::string& file) {
  ActOptions o;
  if (!node || node.IsNull()) return o;
  if (!node.IsMap()) throw std::invalid_argument(file + ": act: expected a map");
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    const YAML::Node& v = entry.second;
    PrimitiveOptions& p = o.primitives;
    if (key == "min_pixels") {
      o.min_pixels = static_cast<int>(read_number(file, v, key, 1, 1e7));
    } else if (key == "world_from_base") {
      if (!v.IsMap()) yaml_fields::fail(file, "act." + key, v, "expected {translation, rotation_rpy}");
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      for (const auto& part : v) {
        const std::string k = part.first.as<std::string>();
        if (k == "translation") {
          pose.translation() = read_vector(file, part.second, key + ".translation");
        } else if (k == "rotation_rpy") {
          const Eigen::Vector3d rpy = read_vector(file, part.second, key + ".rotation_rpy");
          pose.linear() = rotation_from_rpy(rpy.x(), rpy.y(), rpy.z());
        } else {
          yaml_fields::fail(file, "act." + key + "." + k, part.second, "unknown key (translation, rotation_rpy)");
        }
      }
      o.world_from_base = pose;
    } else if (key == "held_point") {
      o.held_point = read_vector(file, v, key);
    } else if (key == "place_clearance") {
      o.targets.place_clearance_m = read_number(file, v, key, 0, 1);
    } else if (key == "approach_height") {
      p.approach_height = read_number(file, v, key, 1e-3, 1);
    } else if (key == "lift_height") {
      p.lift_height = read_number(file, v, key, 1e-3, 1);
    } else if (key == "strike_height") {
      p.strike_height = read_number(file, v, key, 1e-3, 1);
    } else if (key == "strikes") {
      p.strikes = static_cast<int>(read_number(file, v, key, 1, 100));
    } else if (key == "slice_length") {
      p.slice_length = read_number(file, v, key, 1e-3, 1);
    } else if (key == "slices") {
      p.slices = static_cast<int>(read_number(file, v, key, 1, 100));
    } else if (key == "tool_clearance") {
      p.tool_clearance = read_number(file, v, key, 1e-3, 1);
    } else if (key == "scoop_depth") {
      p.scoop_depth = read_number(file, v, key, 0, 0.5);
    } else if (key == "scoop_drag") {
      p.scoop_drag = read_number(file, v, key, 0, 0.5);
    } else {
      yaml_fields::fail(file, "act." + key, v,
                        "unknown key (min_pixels, world_from_base, held_point, place_clearance, approach_height, "
                        "lift_height, strike_height, strikes, slice_length, slices, tool_clearance, scoop_depth, "
                        "scoop_drag)");
    }
  }
  return o;
}

std::string affordance_name(int id) { return affctx::affordance_names().at(static_cast<size_t>(id)); }

nlohmann::json pose_json(const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q(pose.linear());
  return {{"position", vec3_to_json(pose.translation())}, {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}},
          {"matrix", pose_to_json(pose)}};
}

// perceive()'s preconditions: one size for the label map and the depth, and a target for the tasks that need one.
void check_request(const train::Prediction& prediction, const cv::Mat& depth_mm, const ActRequest& request) {
  if (prediction.label.empty() || prediction.label.size() != depth_mm.size())
    throw std::invalid_argument("act: the label map and the depth must be of one size");
  if (task_needs_target(request.task) && !request.target)
    throw std::invalid_argument(std::string("act: ") + task_name(request.task) +
                                " needs a target point in the base frame (--target x,y,z: " +
                                (request.task == Task::kPound ? "the peg's top" : request.task == Task::kCut
                                                                                     ? "a point of the string"
                                                                                     : "the beans") + ")");
}

// The first (most confident) detection with at least min_pixels pixels of each needed affordance; -1: none.
int first_detection_with(const train::Prediction& prediction, const std::vector<int>& needed, int min_pixels) {
  int object = -1;
  for (size_t i = 0; i < prediction.objects.size() && object < 0; ++i) {
    bool enough = true;
    for (int id : needed) enough = enough && prediction.objects[i].pixels[id - 1] >= min_pixels;
    if (enough) object = static_cast<int>(i);
  }
  return object;
}

// Why the geometry gives no target: what was looked for, and why it is not there.
struct GeometryFailure {
  std::string what, why;
};

// How the TCP holds what the arm carries, into `carry`: the grasp target of the detected object (out.grasp) for
// a task that grasps first; else, for a place (out.place), the object to place.
std::optional<GeometryFailure> hold_pose(int first_affordance, const ActOptions& o, ActOutcome& out,
                                         Eigen::Isometry3d* carry) {
  if (first_affordance == kGrasp || first_affordance == kWrapGrasp) {
    out.grasp = grasp_target(out.geometry, first_affordance);
    if (!out.grasp->ok()) return GeometryFailure{"grasp", out.grasp->message};
    *carry = out.grasp->base_from_tcp;
  } else {
    // A place: the arm holds the object to place (the paper's cuboid) at the orientation of a top-down grasp
    // along the base's x axis.
    carry->linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // TCP z down, y across
    out.place = place_target(out.geometry, first_affordance, o.targets);
    if (!out.place->ok())
      return GeometryFailure{affordance_name(first_affordance) + " place point", out.place->message};
  }
  return std::nullopt;
}

// out.target, the point the primitive goes to first: the grasp or place position, or for a tool task the
// request's target once the tool's functional point (out.functional) or cutting edge (out.edge) is found.
std::optional<GeometryFailure> locate_task_target(const ActRequest& request, ActOutcome& out) {
  switch (request.task) {
    case Task::kGrasp:
    case Task::kWrapGrasp:
      out.target = out.grasp->position;
      break;
    case Task::kContain:
    case Task::kSupport:
      out.target = out.place->position;
      break;
    case Task::kPound:
      out.functional = functional_point(out.geometry, kPound, &*out.grasp);
      if (!out.functional->ok()) return GeometryFailure{"pound point", out.functional->message};
      out.target = *request.target;
      break;
    case Task::kCut:
      out.edge = cut_edge(out.geometry, &*out.grasp);
      if (!out.edge->ok()) return GeometryFailure{"cut edge", out.edge->message};
      out.target = *request.target;
      break;
    case Task::kScoop:
      out.functional = functional_point(out.geometry, kScoop, &*out.grasp);
      if (!out.functional->ok()) return GeometryFailure{"scoop point", out.functional->message};
      out.target = *request.target;
      break;
  }
  return std::nullopt;
}

// The task's primitive for a grasp (or carry) pose, from the targets perceive() found in `out`. Throws
// std::invalid_argument where the geometry cannot give it.
std::optional<Primitive> build_primitive(const ActRequest& request, const ActOutcome& out, const ActOptions& o,
                                         const Eigen::Isometry3d& grasp) {
  switch (request.task) {
    case Task::kGrasp:
    case Task::kWrapGrasp: return pick(grasp, o.primitives);
    case Task::kContain: return place_in(grasp, out.place->position, o.held_point, o.primitives);
    case Task::kSupport: return place_on(grasp, out.place->position, o.held_point, o.primitives);
    case Task::kPound: return pound(grasp, out.functional->point, *request.target, o.primitives);
    case Task::kCut:
      return cut(grasp, out.edge->midpoint, out.edge->direction, *request.target, o.primitives);
    case Task::kScoop: {
      const Eigen::Vector3d destination = request.destination ? *request.destination
                                                              : Eigen::Vector3d(*request.target + Eigen::Vector3d(0, 0.15, 0));
      return scoop(grasp, out.functional->point, *request.target, destination, o.primitives);
    }
  }
  return std::nullopt;
}

}  // namespace

Task parse_task(const std::string& name) {
  for (Task t : {Task::kGrasp, Task::kWrapGrasp, Task::kContain, Task::kSupport, Task::kPound, Task::kCut, Task::kScoop})
    if (name == task_name(t)) return t;
  throw std::invalid_argument("unknown task '" + name + "' (grasp, wrap-grasp, contain, support, pound, cut, scoop)");
}

const char* task_name(Task task) {
  switch (task) {
    case Task::kGrasp: return "grasp";
    case Task::kWrapGrasp: return "wrap-grasp";
    case Task::kContain: return "contain";
    case Task::kSupport: return "support";
    case Task::kPound: return "pound";
    case Task::kCut: return "cut";
    case Task::kScoop: return "scoop";
  }
  return "?";
}

bool task_needs_target(Task task) { return task == Task::kPound || task == Task::kCut || task == Task::kScoop; }

std::vector<int> needed_affordances(Task task) {
  switch (task) {
    case Task::kGrasp: return {kGrasp};
    case Task::kWrapGrasp: return {kWrapGrasp};
    case Task::kContain: return {kContain};
    case Task::kSupport: return {kSupport};
    case Task::kPound: return {kGrasp, kPound};
    case Task::kCut: return {kGrasp, kCut};
    case Task::kScoop: return {kGrasp, kScoop};
  }
  return {};
}

ActConfig load_act_config(const std::filesystem::path& file) {
  const YAML::Node root = yaml_fields::load_file(file, "the arm config");
  ActConfig config;
  if (root.IsNull()) return config;
  if (!root.IsMap()) throw std::invalid_argument(file.string() + ": expected a map with arm:, camera:, act:");
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    if (key != "arm" && key != "camera" && key != "act")
      throw std::invalid_argument(file.string() + ":" + std::to_string(entry.first.Mark().line + 1) + ": " + key +
                                  ": unknown section (arm, camera, act)");
  }
  config.arm = parse_arm_model(root["arm"], file.string());
  config.camera = parse_camera(root["camera"], file.string());
  config.act = parse_act(root["act"], file.string());
  return config;
}

ObjectGeometry detection_geometry(const train::Prediction& prediction, int object, const cv::Mat& depth_mm,
                                  const Camera& camera, const GeometryOptions& options,
                                  const datasets::PlaneCandidates* planes) {
  const cv::Mat& label = prediction.label;
  const Camera sized = camera.resized(depth_mm.cols, depth_mm.rows);
  const datasets::PlaneCandidates own = planes ? datasets::PlaneCandidates{}
                                               : frame_planes(depth_mm, sized, &prediction.support_planes);
  return object_geometry({box_pixels(prediction.objects.at(static_cast<size_t>(object)).box, label.cols, label.rows)},
                         label, depth_mm, sized, options, planes ? planes : &own);
}

ActOutcome perceive(const train::Prediction& prediction, const cv::Mat& depth_mm, const Camera& camera_in,
                    const ActRequest& request, const ActConfig& config, std::map<int, ObjectGeometry>* geometry_cache) {
  check_request(prediction, depth_mm, request);
  const Camera camera = camera_in.resized(depth_mm.cols, depth_mm.rows);
  const ActOptions& o = config.act;
  ActOutcome out;
  const auto t0 = std::chrono::steady_clock::now();

  // Perception: the most confident detection with enough pixels of every affordance the task needs.
  const std::vector<int> needed = needed_affordances(request.task);
  out.object = first_detection_with(prediction, needed, o.min_pixels);
  if (out.object < 0) {
    std::string list;
    for (int id : needed) list += (list.empty() ? "" : " and ") + affordance_name(id);
    out.stage = "perception";
    out.message = "no detection has " + std::to_string(o.min_pixels) + " pixels of " + list + " (" +
                  std::to_string(prediction.objects.size()) + " detection(s))";
    return out;
  }
  if (geometry_cache && geometry_cache->count(out.object)) {
    out.geometry = geometry_cache->at(out.object);
  } else {
    out.geometry = detection_geometry(prediction, out.object, depth_mm, camera, o.geometry);
    if (geometry_cache) geometry_cache->emplace(out.object, out.geometry);
  }

  // Geometry: the task's targets.
  const auto fail_geometry = [&](const std::string& what, const std::string& why) {
    out.stage = "geometry";
    out.message = what + ": " + why;
    out.geometry_seconds = seconds_since(t0);
    return out;
  };
  Eigen::Isometry3d carry = Eigen::Isometry3d::Identity();
  if (const auto failure = hold_pose(needed.front(), o, out, &carry)) return fail_geometry(failure->what, failure->why);
  if (const auto failure = locate_task_target(request, out)) return fail_geometry(failure->what, failure->why);
  // The primitive for the carry pose, and again with the gripper turned half a turn.
  const Eigen::Isometry3d flipped = half_turned(carry);
  try {
    out.primitive = *build_primitive(request, out, o, carry);
    out.flipped = build_primitive(request, out, o, flipped);
  } catch (const std::invalid_argument& e) {  // e.g. a cut edge with no horizontal direction to slice along
    return fail_geometry(std::string(task_name(request.task)) + " primitive", e.what());
  }
  out.geometry_seconds = seconds_since(t0);
  out.ok = true;
  out.stage = "geometry";
  return out;
}

void plan(ActOutcome& out, const ActConfig& config, const Eigen::VectorXd& q_start) {
  if (!out.ok) throw std::invalid_argument("act: plan() needs a perceived outcome (stage " + out.stage + ")");
  const auto t0 = std::chrono::steady_clock::now();
  out.path = plan_cartesian_path(config.arm, q_start, out.primitive.gripper_at_start, out.primitive.waypoints,
                                 config.act.path);
  if (!out.path.ok && out.flipped) {
    PlannedPath second = plan_cartesian_path(config.arm, q_start, out.flipped->gripper_at_start, out.flipped->waypoints,
                                             config.act.path);
    if (second.ok) {
      out.path = std::move(second);
      std::swap(out.primitive, *out.flipped);
    }
  }
  out.plan_seconds = seconds_since(t0);
  if (!out.path.ok) {
    out.ok = false;
    out.stage = "plan";
    out.message = out.path.failure ? out.path.failure->message : "the path could not be planned";
    return;
  }
  out.stage = "done";
}

ActOutcome act_on_frame(const train::Prediction& prediction, const cv::Mat& depth_mm, const Camera& camera,
                        const ActRequest& request, const ActConfig& config, const Eigen::VectorXd& q_start) {
  ActOutcome out = perceive(prediction, depth_mm, camera, request, config);
  if (out.ok) plan(out, config, q_start);
  return out;
}

nlohmann::json outcome_to_json(const ActOutcome& outcome, const train::Prediction& prediction, const ActRequest& request) {
  nlohmann::json j;
  j["format"] = "affctx-act-1";
  j["task"] = task_name(request.task);
  j["ok"] = outcome.ok;
  j["stage"] = outcome.stage;
  j["message"] = outcome.message;
  if (request.target) j["request_target"] = vec3_to_json(*request.target);
  if (request.destination) j["request_destination"] = vec3_to_json(*request.destination);
  j["detections"] = prediction.objects.size();
  j["object"] = outcome.object;
  if (outcome.object >= 0) {
    const auto& box = prediction.objects[static_cast<size_t>(outcome.object)].box;
    j["object_box"] = {box[0], box[1], box[2], box[3]};
    nlohmann::json affordances = nlohmann::json::object();
    for (int id = 1; id <= kNumAffordances; ++id) {
      const AffordanceGeometry& g = outcome.geometry[id];
      if (g.pixels == 0) continue;
      nlohmann::json a = {{"status", status_name(g.status)}, {"pixels", g.pixels}, {"points", g.points},
                          {"missing_depth", g.missing_depth}, {"outliers", g.outliers}};
      if (g.ok()) {
        a["centroid"] = vec3_to_json(g.centroid);
        a["axis"] = vec3_to_json(g.axis);
        a["extent_along"] = g.extent_along;
        a["extent_across"] = g.extent_across;
        if (g.height_status == GeometryStatus::kOk) a["height_above_table"] = g.height_centroid;
      }
      if (!g.message.empty()) a["message"] = g.message;
      affordances[affctx::affordance_keys()[static_cast<size_t>(id)]] = a;
    }
    j["geometry"] = affordances;
    j["table_plane_found"] = outcome.geometry.table.found;
  }
  if (outcome.grasp && outcome.grasp->ok()) {
    j["grasp"] = {{"pose", pose_json(outcome.grasp->base_from_tcp)}, {"handle_axis", vec3_to_json(outcome.grasp->handle_axis)},
                  {"width", outcome.grasp->width}};
  }
  if (outcome.place && outcome.place->ok())
    j["place_point"] = {{"position", vec3_to_json(outcome.place->position)}, {"from_rim", outcome.place->from_rim}};
  if (outcome.functional && outcome.functional->ok())
    j["functional_point"] = {{"position", vec3_to_json(outcome.functional->point)},
                             {"offset_from_grasp", vec3_to_json(outcome.functional->offset_from_grasp)},
                             {"along_tool_axis", outcome.functional->along_tool_axis}};
  if (outcome.edge && outcome.edge->ok())
    j["cut_edge"] = {{"midpoint", vec3_to_json(outcome.edge->midpoint)}, {"direction", vec3_to_json(outcome.edge->direction)},
                     {"length", outcome.edge->length}, {"along_tool_axis", outcome.edge->along_tool_axis}};
  if (!outcome.primitive.waypoints.empty()) {
    nlohmann::json waypoints = nlohmann::json::array();
    for (const Waypoint& w : outcome.primitive.waypoints)
      waypoints.push_back({{"label", w.label}, {"tcp", pose_json(w.base_from_tcp)},
                           {"gripper", w.gripper == GripperEvent::none ? "" : w.gripper == GripperEvent::open ? "open" : "close"}});
    j["primitive"] = {{"name", outcome.primitive.name}, {"waypoints", waypoints},
                      {"tcp_from_point", vec3_to_json(outcome.primitive.tcp_from_point)}};
  }
  if (outcome.stage == "plan" || outcome.stage == "done") {
    nlohmann::json plan = {{"ok", outcome.path.ok}, {"samples", outcome.path.trajectory.samples.size()},
                           {"duration_s", outcome.path.trajectory.duration()}};
    if (outcome.path.failure) {
      const PathFailure& f = *outcome.path.failure;
      plan["failure"] = {{"waypoint", f.waypoint}, {"label", f.label}, {"sample", f.sample}, {"joint", f.joint},
                         {"position_error_m", f.position_error}, {"orientation_error_rad", f.orientation_error},
                         {"message", f.message}};
    }
    j["plan"] = plan;
  }
  j["timing"] = {{"inference_s", prediction.seconds}, {"geometry_s", outcome.geometry_seconds},
                 {"plan_s", outcome.plan_seconds}};
  return j;
}

cv::Mat render_act(const cv::Mat& bgr, const train::Prediction& prediction, const ActOutcome& outcome,
                   const Camera& camera_in) {
  cv::Mat out = datasets::render_label_overlay(bgr, prediction.label);
  const Camera camera = camera_in.resized(out.cols, out.rows);
  const auto pixel = [&](const Eigen::Vector3d& p) -> std::optional<cv::Point> {
    const auto uv = camera.project_from_base(p);
    if (!uv) return std::nullopt;
    return cv::Point(static_cast<int>(std::lround(uv->x())), static_cast<int>(std::lround(uv->y())));
  };
  const auto line = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const cv::Scalar& colour, int width) {
    const auto pa = pixel(a), pb = pixel(b);
    if (pa && pb) cv::line(out, *pa, *pb, colour, width, cv::LINE_AA);
  };
  const auto mark = [&](const Eigen::Vector3d& p, const cv::Scalar& colour, const std::string& text) {
    const auto at = pixel(p);
    if (!at) return;
    cv::circle(out, *at, 5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::circle(out, *at, 5, colour, 2, cv::LINE_AA);
    cv::putText(out, text, *at + cv::Point(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3);
    cv::putText(out, text, *at + cv::Point(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1);
  };
  const cv::Scalar white(255, 255, 255), cyan(255, 255, 0), yellow(0, 255, 255), magenta(255, 0, 255);
  if (outcome.object >= 0) {
    const auto& b = prediction.objects[static_cast<size_t>(outcome.object)].box;
    cv::rectangle(out, cv::Point(static_cast<int>(b[0]), static_cast<int>(b[1])),
                  cv::Point(static_cast<int>(b[2]), static_cast<int>(b[3])), white, 1);
  }
  if (outcome.grasp && outcome.grasp->ok()) {
    const GraspTarget& g = *outcome.grasp;
    const Eigen::Vector3d across = g.base_from_tcp.linear().col(1);
    const double half = std::max(0.03, 0.5 * g.width + 0.015);
    line(g.position - 0.5 * std::max(0.04, g.length) * g.handle_axis,
         g.position + 0.5 * std::max(0.04, g.length) * g.handle_axis, cyan, 1);
    line(g.position - half * across, g.position + half * across, white, 2);  // the fingers' closing line
    mark(g.position, white, "grasp");
  }
  if (outcome.place && outcome.place->ok()) mark(outcome.place->position, yellow, "place");
  if (outcome.functional && outcome.functional->ok()) mark(outcome.functional->point, yellow, affordance_name(outcome.functional->affordance));
  if (outcome.edge && outcome.edge->ok()) {
    const CutEdge& e = *outcome.edge;
    line(e.midpoint - 0.5 * e.length * e.direction, e.midpoint + 0.5 * e.length * e.direction, yellow, 2);
    mark(e.midpoint, yellow, "edge");
  }
  // The path of the primitive's point (the gripper, or the tool's functional point) through its waypoints.
  const std::vector<Waypoint>& w = outcome.primitive.waypoints;
  for (size_t k = 1; k < w.size(); ++k)
    line(w[k - 1].base_from_tcp * outcome.primitive.tcp_from_point, w[k].base_from_tcp * outcome.primitive.tcp_from_point,
         magenta, 1);
  if (outcome.stage == "done" || outcome.stage == "plan")
    if (!(outcome.place && outcome.place->ok() && outcome.target == outcome.place->position)) mark(outcome.target, magenta, "target");
  std::string caption = outcome.ok ? std::string("planned: ") + outcome.primitive.name
                                   : "stopped at " + outcome.stage + ": " + outcome.message;
  if (caption.size() > 90) caption = caption.substr(0, 87) + "...";
  cv::putText(out, caption, {8, out.rows - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3);
  cv::putText(out, caption, {8, out.rows - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.5, white, 1);
  return out;
}

}  // namespace affctx::arm
