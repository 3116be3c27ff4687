#include "robot/kinematics.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace affctx::arm {
namespace {

void check_size(const ArmModel& model, const Eigen::VectorXd& q, const char* what) {
  if (q.size() != model.dof())
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(q.size()) + " joint angles for a " +
                                std::to_string(model.dof()) + "-joint arm");
}

}  // namespace

Eigen::Isometry3d dh_transform(double a, double d, double alpha, double theta) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  // RotX(alpha) * TransX(a) * RotZ(theta) * TransZ(d), multiplied out.
  Eigen::Isometry3d t;
  t.matrix() << ct, -st, 0.0, a,          //
      st * ca, ct * ca, -sa, -sa * d,     //
      st * sa, ct * sa, ca, ca * d,       //
      0.0, 0.0, 0.0, 1.0;
  return t;
}

std::vector<Eigen::Isometry3d> link_frames(const ArmModel& model, const Eigen::VectorXd& q) {
  check_size(model, q, "link_frames");
  std::vector<Eigen::Isometry3d> frames;
  frames.reserve(model.joints.size() + 2);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < model.dof(); ++i) {
    const JointSpec& j = model.joints[i];
    t = t * dh_transform(j.a, j.d, j.alpha, q[i] + j.theta_offset);
    frames.push_back(t);
  }
  t = t * dh_transform(model.flange.a, model.flange.d, model.flange.alpha, 0.0);
  frames.push_back(t);
  frames.push_back(t * model.flange_from_tcp);
  return frames;
}

Eigen::Isometry3d forward_kinematics(const ArmModel& model, const Eigen::VectorXd& q) {
  return tcp_pose_and_jacobian(model, q, nullptr);
}

Eigen::Isometry3d tcp_pose_and_jacobian(const ArmModel& model, const Eigen::VectorXd& q, Jacobian* jacobian) {
  check_size(model, q, "forward_kinematics");
  const int n = model.dof();
  // Joint axes and origins are kept while walking out; the Jacobian needs the TCP position, known only at the end.
  Eigen::Matrix<double, 3, Eigen::Dynamic> axes, origins;
  if (jacobian) {
    axes.resize(3, n);
    origins.resize(3, n);
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < n; ++i) {
    const JointSpec& j = model.joints[i];
    t = t * dh_transform(j.a, j.d, j.alpha, q[i] + j.theta_offset);
    if (jacobian) {
      axes.col(i) = t.linear().col(2);
      origins.col(i) = t.translation();
    }
  }
  t = t * dh_transform(model.flange.a, model.flange.d, model.flange.alpha, 0.0) * model.flange_from_tcp;
  if (jacobian) {
    jacobian->resize(6, n);
    const Eigen::Vector3d p = t.translation();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d z = axes.col(i);
      jacobian->block<3, 1>(0, i) = z.cross(p - origins.col(i));
      jacobian->block<3, 1>(3, i) = z;
    }
  }
  return t;
}

Jacobian geometric_jacobian(const ArmModel& model, const Eigen::VectorXd& q) {
  Jacobian j;
  tcp_pose_and_jacobian(model, q, &j);
  return j;
}

}  // namespace affctx::arm
