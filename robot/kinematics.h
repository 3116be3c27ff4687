// Forward kinematics and the geometric Jacobian of an ArmModel, for any number of (revolute) joints.
// Requires q to have model.dof() entries (std::invalid_argument otherwise); limits are not checked here.
// Guarantees poses in the base frame, metres; the Jacobian is 6 x n, linear rows (m/rad) then angular (rad/rad).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "robot/arm_model.h"

namespace affctx::arm {

using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// The frame of DH row (a, d, alpha) turned by theta: RotX(alpha) * TransX(a) * RotZ(theta) * TransZ(d).
Eigen::Isometry3d dh_transform(double a, double d, double alpha, double theta);

// base_from_tcp at joint angles q.
Eigen::Isometry3d forward_kinematics(const ArmModel& model, const Eigen::VectorXd& q);

// Every frame along the chain in the base frame: joint frames 1..n (frame i turns about its own z with q_i), then
// the flange, then the TCP; n + 2 poses.
std::vector<Eigen::Isometry3d> link_frames(const ArmModel& model, const Eigen::VectorXd& q);

// The geometric Jacobian at the TCP in the base frame: [v; w] = J * dq, v the TCP origin's velocity, w the angular
// velocity. Column i = [z_i x (p_tcp - p_i); z_i] for the axis z_i and origin p_i of joint frame i.
Jacobian geometric_jacobian(const ArmModel& model, const Eigen::VectorXd& q);

// Both in one pass over the chain (what the IK evaluates at every iteration). `jacobian` may be null.
Eigen::Isometry3d tcp_pose_and_jacobian(const ArmModel& model, const Eigen::VectorXd& q, Jacobian* jacobian);

}  // namespace affctx::arm
