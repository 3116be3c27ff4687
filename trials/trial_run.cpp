#include "trials/trial_run.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "datasets/label_overlay.h"
#include "datasets/umd_format.h"

namespace affctx::arm::trial_run {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

int grasp_affordance(const TrueObject& o) {
  return o.has(kGrasp) ? kGrasp : kWrapGrasp;
}

Camera scene_camera(const sim::TabletopScene& scene, const Eigen::Isometry3d& world_from_base) {
  Camera camera;
  camera.intrinsics = scene.intrinsics;
  camera.base_from_camera = world_from_base.inverse() * scene.world_from_camera;
  return camera;
}

int find_category(const std::vector<TrueObject>& objects, const std::string& category) {
  for (size_t k = 0; k < objects.size(); ++k)
    if (objects[k].category == category) return static_cast<int>(k);
  return -1;
}

int detection_object(const train::Prediction& prediction, int detection, int affordance, const cv::Mat& instance,
                     const std::vector<TrueObject>& objects) {
  double fraction = 0;
  const int value = detection_instance(prediction, detection, affordance, instance, &fraction);
  if (value == 0 || fraction < 0.5) return -1;
  for (size_t k = 0; k < objects.size(); ++k)
    if (objects[k].instance == value) return static_cast<int>(k);
  return -1;
}

std::vector<Eigen::Isometry3d> swept_waypoints(const Primitive& primitive, size_t from, int steps) {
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

int event_waypoint(const Primitive& primitive, GripperEvent event) {
  for (size_t w = 0; w < primitive.waypoints.size(); ++w)
    if (primitive.waypoints[w].gripper == event) return static_cast<int>(w);
  return -1;
}

Replay replay(const SimulatedArm& arm, const std::map<std::string, int>& object_of_name,
              const std::vector<TrueObject>& objects, const TrialOptions& options, Rng& noise, int grasp_on) {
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

}  // namespace affctx::arm::trial_run
