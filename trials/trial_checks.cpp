#include "trials/trial_checks.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "robot/arm_model.h"
#include "sim/affordance_truth.h"

namespace affctx::arm {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kLabels = 8;  // 0 (none) and the seven affordance ids

std::string cm(double metres) { return format_fixed(metres * 100, 1) + " cm"; }

// A check on an object without the region it needs: "<what>-no-region".
Check no_region(const TrueObject& object, const std::string& what) {
  Check c;
  c.kind = what + "-no-region";
  c.message = object.name + " has no true region of the affordance the " + what + " needs";
  return c;
}

Eigen::AlignedBox3d box_at(const sim::ToolModel& model, const Eigen::Isometry3d& pose) {
  Eigen::AlignedBox3d b;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner((k & 1) ? model.aabb_max.x() : model.aabb_min.x(),
                                 (k & 2) ? model.aabb_max.y() : model.aabb_min.y(),
                                 (k & 4) ? model.aabb_max.z() : model.aabb_min.z());
    b.extend(pose * corner);
  }
  return b;
}

double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// The gripper as two boxes in the TCP frame (z the approach, out of the fingers; y the closing direction): the
// fingers from the TCP back 4.5 cm, and the hand behind them. Sampled on a 3x3x3 grid each, corners included.
std::vector<Eigen::Vector3d> gripper_points(bool closed) {
  struct Box { Eigen::Vector3d lo, hi; };
  const double half_open = closed ? 0.012 : 0.045;
  const std::array<Box, 2> boxes = {Box{{-0.01, -half_open, -0.045}, {0.01, half_open, 0.0}},
                                    Box{{-0.03, -0.1, -0.11}, {0.03, 0.1, -0.045}}};
  std::vector<Eigen::Vector3d> points;
  for (const Box& b : boxes)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          points.push_back(b.lo + (b.hi - b.lo).cwiseProduct(Eigen::Vector3d(i, j, k) / 2.0));
  return points;
}

}  // namespace

bool TrueObject::has(int affordance) const {
  return affordance > 0 && affordance < static_cast<int>(region_points.size()) &&
         !region_points[static_cast<size_t>(affordance)].empty();
}

std::vector<Eigen::Vector3d> TrueObject::region(int affordance, const std::optional<Eigen::Isometry3d>& pose) const {
  std::vector<Eigen::Vector3d> out;
  if (!has(affordance)) return out;
  const Eigen::Isometry3d& at = pose ? *pose : base_from_object;
  for (const auto& p : region_points[static_cast<size_t>(affordance)]) out.push_back(at * p);
  return out;
}

Eigen::AlignedBox3d TrueObject::box(const std::optional<Eigen::Isometry3d>& pose) const {
  return box_at(*model, pose ? *pose : base_from_object);
}

Eigen::Vector3d TrueObject::centre(const std::optional<Eigen::Isometry3d>& pose) const {
  return (pose ? *pose : base_from_object) * ((model->aabb_min + model->aabb_max) / 2);
}

std::vector<TrueObject> true_objects(const sim::TabletopScene& scene, const Eigen::Isometry3d& world_from_base,
                                     double spacing) {
  const Eigen::Isometry3d base_from_world = world_from_base.inverse();
  std::vector<TrueObject> out;
  for (const auto& o : scene.objects) {
    TrueObject t;
    t.name = o.name;
    t.category = o.category;
    t.instance = o.instance;
    t.model = &o.model;
    t.base_from_object = base_from_world * o.world_from_object;
    t.region_points.resize(kLabels);
    for (const auto& r : sim::affordance_regions(o.model, sim::Pose::Identity(), spacing))
      t.region_points.at(static_cast<size_t>(r.affordance)) = r.points;
    out.push_back(std::move(t));
  }
  for (const auto& p : scene.props) {
    TrueObject t;
    t.name = p.name;
    t.category = p.prop.kind;
    t.instance = p.instance;
    t.prop = true;
    t.model = &p.prop.model;
    t.base_from_object = base_from_world * p.world_from_prop;
    t.region_points.resize(kLabels);
    t.prop_target = base_from_world * p.target_world;
    out.push_back(std::move(t));
  }
  return out;
}

std::map<int, cv::Rect> instance_boxes(const cv::Mat& instance) {
  std::map<int, std::array<int, 4>> extent;  // x1, y1, x2, y2
  for (int y = 0; y < instance.rows; ++y) {
    const uint8_t* row = instance.ptr<uint8_t>(y);
    for (int x = 0; x < instance.cols; ++x) {
      if (row[x] == 0) continue;
      const auto [it, fresh] = extent.try_emplace(row[x], std::array<int, 4>{x, y, x, y});
      if (fresh) continue;
      auto& e = it->second;
      e = {std::min(e[0], x), std::min(e[1], y), std::max(e[2], x), std::max(e[3], y)};
    }
  }
  std::map<int, cv::Rect> boxes;
  for (const auto& [value, e] : extent) boxes.emplace(value, cv::Rect(e[0], e[1], e[2] - e[0] + 1, e[3] - e[1] + 1));
  return boxes;
}

Box corner_box(const cv::Rect& r) {
  return {static_cast<float>(r.x), static_cast<float>(r.y), static_cast<float>(r.x + r.width - 1),
          static_cast<float>(r.y + r.height - 1)};
}

train::Prediction truth_prediction(const sim::TabletopScene& scene, const sim::TabletopFrame& frame,
                                   std::vector<std::string>* categories) {
  train::Prediction truth;
  truth.label = frame.label;
  if (categories) categories->clear();
  const std::map<int, cv::Rect> boxes = instance_boxes(frame.instance);
  for (const auto& o : scene.objects) {
    const auto box = boxes.find(o.instance);
    if (box == boxes.end()) continue;  // hidden behind another object
    const cv::Rect& r = box->second;
    const cv::Mat mask = frame.instance == o.instance;
    train::PredictedObject object;
    object.box = corner_box(r);
    object.objectness = 1;
    // Its affordances on its own pixels (a box around a spoon in a bowl holds the bowl's contain pixels too).
    cv::Mat own = cv::Mat::zeros(frame.label.size(), frame.label.type());
    frame.label.copyTo(own, mask);
    train::count_affordances(own, {}, object);
    truth.objects.push_back(object);
    if (categories) categories->push_back(o.category);
  }
  return truth;
}

Check check_grasp(const TrueObject& object, int affordance, const Eigen::Isometry3d& base_from_tcp,
                  const CheckOptions& options) {
  Check c;
  const std::vector<Eigen::Vector3d> region = object.region(affordance);
  if (region.empty()) return no_region(object, "grasp");
  const Eigen::Vector3d p = base_from_tcp.translation();
  const Eigen::Isometry3d tcp_from_base = base_from_tcp.inverse();
  // What the fingers close on: the object's surface points in the volume the fingers sweep, 2 cm along the pads
  // (the TCP's x), the jaws' width across (y), from the fingertips 4.5 cm up along the approach (z, pointing down
  // out of the fingers, so above is -z), 1 cm beyond the tips.
  // A container's inside (contain) is out of the fingers' reach from outside, and not counted.
  int on_target = 0, on_other = 0;
  double nearest = std::numeric_limits<double>::infinity();
  for (int a = 1; a < kLabels; ++a) {
    if (a == affctx::kContain && affordance != a) continue;
    for (const auto& q : object.region(a)) {
      const Eigen::Vector3d t = tcp_from_base * q;
      if (a == affordance) nearest = std::min(nearest, (q - p).norm());
      if (std::abs(t.x()) <= 0.01 && std::abs(t.y()) <= options.max_opening / 2 && t.z() >= -0.045 && t.z() <= 0.01)
        ++(a == affordance ? on_target : on_other);
    }
  }
  // The closing point itself must lie over the region: the nearest region point across the approach.
  double across = std::numeric_limits<double>::infinity();
  for (const auto& q : region) across = std::min(across, (tcp_from_base * q).head<2>().norm());
  if (across > options.on_region) {
    c.kind = "grasp-off-region";
    c.message = "the closing point is " + cm(across) + " beside the true region";
    return c;
  }
  if (on_target == 0 || on_other > on_target) {
    c.kind = "grasp-off-region";
    c.message = on_target == 0 ? "the fingers close on none of the true region (its nearest point " + cm(nearest) + " away)"
                               : "the fingers close mostly on another part (" + std::to_string(on_other) + " points of it, " +
                                     std::to_string(on_target) + " of the region)";
    return c;
  }
  // The handle's axis near the closing point: the principal direction of the region's points within 5 cm.
  std::vector<Eigen::Vector3d> local;
  for (const auto& q : region)
    if ((q - p).norm() < 0.05) local.push_back(q);
  if (local.size() < 3) local = region;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& q : local) mean += q;
  mean /= static_cast<double>(local.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& q : local) cov += (q - mean) * (q - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d axis = eig.eigenvectors().col(2);
  const Eigen::Vector3d closing = base_from_tcp.linear().col(1).normalized();
  // An elongated region has an axis to grasp across; a round one (a ball, a lid) can be closed on from any side.
  const bool elongated = eig.eigenvalues()(2) > 2.0 * eig.eigenvalues()(1);
  const double off_across = std::asin(std::min(1.0, std::abs(closing.dot(axis)))) * 180 / kPi;
  if (elongated && off_across > options.max_angle_deg) {
    c.kind = "grasp-angle";
    c.message = "the fingers close " + format_fixed(off_across, 0) + " degrees off across the handle (at most " +
                format_fixed(options.max_angle_deg, 0) + ")";
    return c;
  }
  // The jaws: the region's cross-section under the fingers (its points within 1 cm of the closing point along the
  // pads, within the fingers' length) must be narrower than the hand opens; closing centres it between them.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& q : region) {
    const Eigen::Vector3d t = tcp_from_base * q;
    if (std::abs(t.x()) <= 0.01 && t.z() >= -0.045 && t.z() <= 0.01) {
      lo = std::min(lo, t.y());
      hi = std::max(hi, t.y());
    }
  }
  if (hi - lo > options.max_opening) {
    c.kind = "grasp-jaws";
    c.message = "the region is " + cm(hi - lo) + " across under the fingers (the hand opens " + cm(options.max_opening) + ")";
    return c;
  }
  c.ok = true;
  c.message = std::to_string(on_target) + " region points between the fingers, " + cm(hi - lo) + " across, " +
              format_fixed(off_across, 0) + " degrees off across";
  return c;
}

Check check_place(const TrueObject& target, int affordance, const Eigen::Vector3d& bottom,
                  const Eigen::Vector3d& centre, const CheckOptions& options) {
  Check c;
  const std::vector<Eigen::Vector3d> region = target.region(affordance);
  if (region.empty()) return no_region(target, "place");
  double horizontal = std::numeric_limits<double>::infinity(), region_top = -1e9;
  double near_low = 1e9, near_high = -1e9;
  for (const auto& q : region) {
    const double d = (q - centre).head<2>().norm();
    horizontal = std::min(horizontal, d);
    region_top = std::max(region_top, q.z());
    if (d <= 2 * options.place_horizontal) {
      near_low = std::min(near_low, q.z());
      near_high = std::max(near_high, q.z());
    }
  }
  if (horizontal > options.place_horizontal) {
    c.kind = "place-off-region";
    c.message = "the released object's centre is " + cm(horizontal) + " beside the true region";
    return c;
  }
  // A container holds anything between its floor and its rim; a support carries it at its surface.
  const bool contain = affordance == affctx::kContain;
  const double low = near_low - options.place_below;
  const double high = (contain ? region_top : near_high) + options.place_above;
  if (bottom.z() < low) {
    c.kind = "place-too-low";
    c.message = "the released object's bottom is " + cm(low + options.place_below - bottom.z()) +
                " inside the surface under it";
    return c;
  }
  if (bottom.z() > high) {
    c.kind = "place-too-high";
    c.message = "the released object's bottom is " + cm(bottom.z() - high + options.place_above) + " above the " +
                (contain ? "rim" : "surface");
    return c;
  }
  c.ok = true;
  c.message = "centre " + cm(horizontal) + " from the region, bottom " + cm(bottom.z() - near_low) + " above it";
  return c;
}

Check check_tool_use(const TrueObject& tool, int affordance, const std::vector<Eigen::Isometry3d>& tool_poses,
                     const TrueObject& prop, const CheckOptions& options) {
  Check c;
  const char* verb = affordance == affctx::kPound ? "pound" : affordance == affctx::kCut ? "cut" : "scoop";
  if (!tool.has(affordance)) return no_region(tool, verb);
  // The string runs along the prop's x axis between its posts (sim/props.h), inside the posts' feet.
  const Eigen::Vector3d along = prop.base_from_object.linear().col(0);
  const double half = (prop.model->aabb_max.x() - prop.model->aabb_min.x()) / 2 - 0.035;
  const Eigen::Vector3d a = prop.prop_target - half * along, b = prop.prop_target + half * along;
  const Eigen::AlignedBox3d heap = prop.box();
  double best = std::numeric_limits<double>::infinity();
  for (const auto& pose : tool_poses)
    for (const auto& q : tool.region(affordance, pose)) {
      if (affordance == affctx::kPound) {
        best = std::min(best, (q - prop.prop_target).norm());
      } else if (affordance == affctx::kCut) {
        best = std::min(best, segment_distance(q, a, b));
      } else {
        // Inside the heap's box, below its top: its distance outside the box (0 inside).
        best = std::min(best, heap.exteriorDistance(q));
      }
    }
  const double limit = affordance == affctx::kPound ? options.strike : affordance == affctx::kCut ? options.cut : 0.0;
  if (best > limit + 1e-9) {
    c.kind = std::string(verb) + "-missed";
    c.message = std::string("the true ") + verb + " region came no nearer than " + cm(best) + " to the " + prop.category;
    return c;
  }
  c.ok = true;
  c.message = std::string("the true ") + verb + " region reached the " + prop.category + " (" + cm(best) + ")";
  return c;
}

Check check_collisions(const std::vector<SweptSample>& samples, const std::vector<TrueObject>& objects,
                       const std::vector<int>& allowed, const CheckOptions& options) {
  Check c;
  const std::vector<Eigen::Vector3d> open = gripper_points(false), closed = gripper_points(true);
  const auto is_allowed = [&](int k) { return std::find(allowed.begin(), allowed.end(), k) != allowed.end(); };
  // Each object's box in its own frame: a point is inside when object_from_base * p lies in the model's box.
  std::vector<Eigen::Isometry3d> object_from_base;
  for (const auto& o : objects) object_from_base.push_back(o.base_from_object.inverse());
  const auto inside = [&](size_t k, const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = object_from_base[k] * p;
    return (q.array() >= objects[k].model->aabb_min.array()).all() && (q.array() <= objects[k].model->aabb_max.array()).all();
  };
  // The held object's surface, every fourth point of its regions, in its own frame.
  std::map<int, std::vector<Eigen::Vector3d>> held_surface;
  for (const auto& s : samples)
    if (s.held >= 0 && !held_surface.count(s.held)) {
      auto& points = held_surface[s.held];
      const TrueObject& held = objects.at(static_cast<size_t>(s.held));
      for (const auto& region : held.region_points)
        for (size_t i = 0; i < region.size(); i += 4) points.push_back(region[i]);
    }
  for (size_t s = 0; s < samples.size(); ++s) {
    const SweptSample& sample = samples[s];
    const auto collide = [&](const std::string& with, const std::string& what) {
      c.kind = "collision-" + with;
      c.message = what + " at sample " + std::to_string(s) + (sample.label.empty() ? "" : " (" + sample.label + ")");
      return c;
    };
    const auto other = [&](size_t k) { return !is_allowed(static_cast<int>(k)) && static_cast<int>(k) != sample.held; };
    for (const auto& local : sample.closed ? closed : open) {
      const Eigen::Vector3d p = sample.base_from_tcp * local;
      if (p.z() < -options.table_clearance) return collide("table", "the gripper " + cm(-p.z()) + " below the table top");
      for (size_t k = 0; k < objects.size(); ++k)
        if (other(k) && inside(k, p)) return collide(objects[k].category, "the gripper inside " + objects[k].name + "'s box");
    }
    if (sample.held >= 0) {
      const TrueObject& held = objects.at(static_cast<size_t>(sample.held));
      for (const auto& local : held_surface[sample.held]) {
        const Eigen::Vector3d p = sample.base_from_held * local;
        if (p.z() < -options.table_clearance)
          return collide("table", held.name + " " + cm(-p.z()) + " below the table top");
        for (size_t k = 0; k < objects.size(); ++k)
          if (other(k) && inside(k, p)) return collide(objects[k].category, held.name + " inside " + objects[k].name + "'s box");
      }
    }
  }
  c.ok = true;
  return c;
}

int detection_instance(const train::Prediction& prediction, int detection, int affordance, const cv::Mat& instance,
                       double* fraction) {
  const train::PredictedObject& o = prediction.objects.at(static_cast<size_t>(detection));
  const int x1 = std::max(0, static_cast<int>(o.box[0])), y1 = std::max(0, static_cast<int>(o.box[1]));
  const int x2 = std::min(instance.cols - 1, static_cast<int>(o.box[2]));
  const int y2 = std::min(instance.rows - 1, static_cast<int>(o.box[3]));
  std::map<int, int> counts;
  int total = 0;
  for (int y = y1; y <= y2; ++y)
    for (int x = x1; x <= x2; ++x)
      if (affordance < 0 ? prediction.label.at<uint8_t>(y, x) != 0 : prediction.label.at<uint8_t>(y, x) == affordance) {
        ++counts[instance.at<uint8_t>(y, x)];
        ++total;
      }
  int best = 0, best_count = 0;
  for (const auto& [value, count] : counts)
    if (count > best_count) {
      best = value;
      best_count = count;
    }
  if (fraction) *fraction = total > 0 ? static_cast<double>(best_count) / total : 0.0;
  return best;
}

}  // namespace affctx::arm
