#include "robot/arm_model.h"

#include "core/rotation.h"
#include "core/yaml_fields.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace affctx::arm {
namespace {


std::string number_text(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

using yaml_fields::fail;
using yaml_fields::reject_unknown_keys;
using yaml_fields::require_map;
using yaml_fields::number;
using yaml_fields::numbers;

JointSpec read_joint(const YAML::Node& node, const JointSpec* defaults, const std::string& where,
                     const std::string& key) {
  require_map(node, where, key);
  reject_unknown_keys(node, {"a", "d", "alpha", "theta_offset", "limits", "max_velocity"}, where, key);
  JointSpec joint = defaults ? *defaults : JointSpec{};
  auto scalar = [&](const char* name, double& field) {
    if (node[name]) {
      field = number(node[name], where, key + "." + name);
    } else if (!defaults && std::string(name) != "theta_offset") {
      fail(where, key + "." + name, node, "missing (a joint beyond the Panda's seven has no default)");
    }
  };
  scalar("a", joint.a);
  scalar("d", joint.d);
  scalar("alpha", joint.alpha);
  scalar("theta_offset", joint.theta_offset);
  scalar("max_velocity", joint.max_velocity);
  if (node["limits"]) {
    const auto limits = numbers(node["limits"], where, key + ".limits", 2);
    if (!(limits[0] < limits[1]))
      fail(where, key + ".limits", node["limits"],
           "lower " + number_text(limits[0]) + " must be below upper " + number_text(limits[1]));
    joint.lower = limits[0];
    joint.upper = limits[1];
  } else if (!defaults) {
    fail(where, key + ".limits", node, "missing (a joint beyond the Panda's seven has no default)");
  }
  if (!(joint.max_velocity > 0.0))
    fail(where, key + ".max_velocity", node["max_velocity"], "must be > 0, got " + number_text(joint.max_velocity));
  return joint;
}

}  // namespace

bool ArmModel::within_limits(const Eigen::VectorXd& q, double tolerance) const {
  if (q.size() != dof()) return false;
  for (int i = 0; i < dof(); ++i) {
    if (!std::isfinite(q[i]) || q[i] < joints[i].lower - tolerance || q[i] > joints[i].upper + tolerance) return false;
  }
  return true;
}

Eigen::VectorXd ArmModel::clamp_to_limits(const Eigen::VectorXd& q) const {
  if (q.size() != dof())
    throw std::invalid_argument("clamp_to_limits: " + std::to_string(q.size()) + " joint angles for a " +
                                std::to_string(dof()) + "-joint arm");
  Eigen::VectorXd out = q;
  for (int i = 0; i < dof(); ++i) out[i] = std::min(std::max(q[i], joints[i].lower), joints[i].upper);
  return out;
}

void ArmModel::validate() const {
  auto bad = [](const std::string& key, const std::string& message) {
    throw std::invalid_argument(key + ": " + message);
  };
  if (joints.empty()) bad("arm.joints", "an arm needs at least one joint");
  for (int i = 0; i < dof(); ++i) {
    const JointSpec& j = joints[i];
    const std::string key = "arm.joints[" + std::to_string(i) + "]";
    for (double v : {j.a, j.d, j.alpha, j.theta_offset, j.lower, j.upper, j.max_velocity})
      if (!std::isfinite(v)) bad(key, "every value must be finite");
    if (!(j.lower < j.upper)) bad(key + ".limits", "lower " + number_text(j.lower) + " must be below upper " + number_text(j.upper));
    if (!(j.max_velocity > 0.0)) bad(key + ".max_velocity", "must be > 0, got " + number_text(j.max_velocity));
  }
  for (double v : {flange.a, flange.d, flange.alpha})
    if (!std::isfinite(v)) bad("arm.flange", "every value must be finite");
  const Eigen::Matrix3d r = flange_from_tcp.linear();
  if (!flange_from_tcp.matrix().allFinite() || (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
      r.determinant() < 0.0)
    bad("arm.tool", "flange_from_tcp must be a finite rigid transform");
  if (ready.size() != dof())
    bad("arm.ready", std::to_string(ready.size()) + " joint angles for a " + std::to_string(dof()) + "-joint arm");
  for (int i = 0; i < dof(); ++i)
    if (!(ready[i] >= joints[i].lower && ready[i] <= joints[i].upper))
      bad("arm.ready[" + std::to_string(i) + "]", number_text(ready[i]) + " is outside the joint's limits [" +
                                                      number_text(joints[i].lower) + ", " + number_text(joints[i].upper) + "]");
}

ArmModel panda() {
  ArmModel m;
  m.name = "panda";
  // Franka's control-parameter documentation (modified DH), limits in rad, velocities in rad/s.
  m.joints = {
      {0.0, 0.333, 0.0, 0.0, -2.8973, 2.8973, 2.175},
      {0.0, 0.0, -kPi / 2, 0.0, -1.7628, 1.7628, 2.175},
      {0.0, 0.316, kPi / 2, 0.0, -2.8973, 2.8973, 2.175},
      {0.0825, 0.0, kPi / 2, 0.0, -3.0718, -0.0698, 2.175},
      {-0.0825, 0.384, -kPi / 2, 0.0, -2.8973, 2.8973, 2.61},
      {0.0, 0.0, kPi / 2, 0.0, -0.0175, 3.7525, 2.61},
      {0.088, 0.0, kPi / 2, 0.0, -2.8973, 2.8973, 2.61},
  };
  m.flange = {0.0, 0.107, 0.0};
  m.flange_from_tcp = Eigen::Translation3d(0.0, 0.0, 0.1034) * Eigen::AngleAxisd(-kPi / 4, Eigen::Vector3d::UnitZ());
  m.ready.resize(7);
  m.ready << 0.0, -kPi / 4, 0.0, -3 * kPi / 4, 0.0, kPi / 2, kPi / 4;
  return m;
}

ArmModel parse_arm_model(const YAML::Node& node, const std::string& where) {
  ArmModel model = panda();
  if (!node.IsDefined() || node.IsNull()) return model;
  require_map(node, where, "arm");
  reject_unknown_keys(node, {"name", "joints", "flange", "tool", "ready"}, where, "arm");

  if (node["name"]) {
    if (!node["name"].IsScalar()) fail(where, "arm.name", node["name"], "expected a name");
    model.name = node["name"].Scalar();
  }
  if (node["joints"]) {
    const YAML::Node& list = node["joints"];
    if (!list.IsSequence() || list.size() == 0) fail(where, "arm.joints", list, "expected a non-empty list of joints");
    const ArmModel defaults = panda();
    model.joints.clear();
    for (size_t i = 0; i < list.size(); ++i) {
      const JointSpec* fallback = i < defaults.joints.size() ? &defaults.joints[i] : nullptr;
      model.joints.push_back(read_joint(list[i], fallback, where, "arm.joints[" + std::to_string(i) + "]"));
    }
  }
  if (node["flange"]) {
    const YAML::Node& f = node["flange"];
    require_map(f, where, "arm.flange");
    reject_unknown_keys(f, {"a", "d", "alpha"}, where, "arm.flange");
    if (f["a"]) model.flange.a = number(f["a"], where, "arm.flange.a");
    if (f["d"]) model.flange.d = number(f["d"], where, "arm.flange.d");
    if (f["alpha"]) model.flange.alpha = number(f["alpha"], where, "arm.flange.alpha");
  }
  if (node["tool"]) {
    const YAML::Node& t = node["tool"];
    require_map(t, where, "arm.tool");
    reject_unknown_keys(t, {"translation", "rpy"}, where, "arm.tool");
    Eigen::Vector3d translation = model.flange_from_tcp.translation();
    Eigen::Matrix3d rotation = model.flange_from_tcp.linear();
    if (t["translation"]) {
      const auto v = numbers(t["translation"], where, "arm.tool.translation", 3);
      translation = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    if (t["rpy"]) {
      const auto v = numbers(t["rpy"], where, "arm.tool.rpy", 3);
      rotation = rotation_from_rpy(v[0], v[1], v[2]);
    }
    model.flange_from_tcp.setIdentity();
    model.flange_from_tcp.translation() = translation;
    model.flange_from_tcp.linear() = rotation;
  }
  if (node["ready"]) {
    const auto v = numbers(node["ready"], where, "arm.ready", model.dof());
    model.ready = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  } else if (model.dof() != 7) {
    fail(where, "arm.ready", node, "missing: an arm that is not the Panda's seven joints needs its ready pose");
  }
  try {
    model.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
  return model;
}

std::string format_fixed(double value, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << value;
  return s.str();
}

ArmModel load_arm_model(const std::filesystem::path& file) {
  const YAML::Node root = yaml_fields::load_file(file, "the arm model file");
  if (root.IsNull()) return panda();
  if (!root.IsMap()) throw std::invalid_argument(file.string() + ": expected a map with an `arm:` section");
  return parse_arm_model(root["arm"], file.string());
}

}  // namespace affctx::arm
