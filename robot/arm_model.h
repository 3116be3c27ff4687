// ArmModel: a serial arm of revolute joints described by a modified (Craig) Denavit-Hartenberg table, its flange,
// the tool (hand) mounted on the flange and a ready pose. Metres and radians; the base frame has z up.
// Requires nothing at construction; validate() checks it (finite numbers, lower < upper, positive velocities, a
// ready pose of the right size within limits, a rigid tool) and parse_arm_model() always returns a valid model.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace affctx::arm {

// One row of the modified DH table: frame i follows frame i-1 by RotX(alpha) * TransX(a) * RotZ(theta) * TransZ(d),
// theta = q_i + theta_offset (so a and alpha are Craig's a_{i-1}, alpha_{i-1}). The joint turns about z of frame i.
struct JointSpec {
  double a = 0.0;             // m
  double d = 0.0;             // m
  double alpha = 0.0;         // rad
  double theta_offset = 0.0;  // rad, added to the joint angle
  double lower = 0.0;         // rad, lowest allowed joint angle
  double upper = 0.0;         // rad, highest allowed joint angle
  double max_velocity = 0.0;  // rad/s
};

// The fixed link from the last joint's frame to the flange, a DH row without a joint (theta = 0).
struct FlangeSpec {
  double a = 0.0;
  double d = 0.0;
  double alpha = 0.0;
};

struct ArmModel {
  std::string name;
  std::vector<JointSpec> joints;
  FlangeSpec flange;
  // The tool centre point (TCP) in the flange frame. For the Panda with its hand: 0.1034 m out along the flange z,
  // turned -pi/4 about z (Corke's models.DH.Panda), so that in the TCP frame z is the approach direction (out of
  // the fingers) and y is the direction the fingers close along; x completes the right-handed frame.
  Eigen::Isometry3d flange_from_tcp = Eigen::Isometry3d::Identity();
  Eigen::VectorXd ready;  // joint angles of the ready pose

  int dof() const { return static_cast<int>(joints.size()); }
  // True when q has dof() entries, all finite and within [lower - tolerance, upper + tolerance].
  bool within_limits(const Eigen::VectorXd& q, double tolerance = 0.0) const;
  // q moved into the limits, entry by entry (q must have dof() entries).
  Eigen::VectorXd clamp_to_limits(const Eigen::VectorXd& q) const;
  // Throws std::invalid_argument naming the first bad field ("arm.joints[3].limits: lower ... >= upper ...").
  void validate() const;
};

// The Franka Emika Panda with the Franka hand: Franka's modified DH table, joint and velocity limits, flange at
// 0.107 m, TCP 0.1034 m beyond the flange, ready pose (0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4).
ArmModel panda();

// Reads the value of a YAML `arm:` section. Every key is optional and defaults to panda():
//   name: panda
//   joints: [{a, d, alpha, theta_offset, limits: [lower, upper], max_velocity}, ...]   (replaces the whole table;
//            an entry's missing keys take the Panda joint of the same index; entries beyond the seventh must give
//            a, d, alpha, limits and max_velocity, theta_offset defaults to 0)
//   flange: {a, d, alpha}
//   tool: {translation: [x, y, z], rpy: [roll, pitch, yaw]}   (flange_from_tcp = T(xyz) * Rz(yaw) Ry(pitch) Rx(roll))
//   ready: [q1, ..., qn]   (required when the table does not have seven joints)
// Unknown keys, wrong shapes and invalid values throw std::invalid_argument "<where>: arm.<key>: <what>"; a null or
// missing node gives panda().
ArmModel parse_arm_model(const YAML::Node& node, const std::string& where);

// Reads the `arm:` section of a YAML file (other top-level sections are left to their readers); a file without an
// `arm:` section gives panda(). Throws std::runtime_error for an unreadable or malformed file, naming it.
ArmModel load_arm_model(const std::filesystem::path& file);

// `value` with `digits` decimals, for messages.
std::string format_fixed(double value, int digits);

}  // namespace affctx::arm
