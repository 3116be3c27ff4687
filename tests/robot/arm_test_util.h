// Shared by the arm tests: seeded random joint angles and pose comparisons.
#pragma once

#include <Eigen/Geometry>
#include <random>

#include "robot/arm_model.h"

namespace affctx::arm::testing {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Uniform within the limits, shrunk by `margin` rad on each side.
inline Eigen::VectorXd random_q(const ArmModel& model, std::mt19937& rng, double margin = 0.0) {
  Eigen::VectorXd q(model.dof());
  for (int i = 0; i < model.dof(); ++i)
    q[i] = std::uniform_real_distribution<double>(model.joints[i].lower + margin, model.joints[i].upper - margin)(rng);
  return q;
}

inline Eigen::Isometry3d moved(const Eigen::Isometry3d& pose, const Eigen::Vector3d& by) {
  Eigen::Isometry3d p = pose;
  p.translation() += by;
  return p;
}

inline double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace affctx::arm::testing
