// Rotations as readers, solvers and checks use them: roll-pitch-yaw (URDF's convention), the rotation
// vector (log map), and the rotation nearest a matrix (snapping typed or averaged matrices onto SO(3)).
#pragma once

#include <Eigen/Core>

namespace affctx {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double radians(double degrees) { return degrees * kPi / 180; }

// Rotation from roll, pitch, yaw about the fixed x, y, z axes (URDF's rpy): R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw);

// The rotation vector of r (axis times angle, angle in [0, pi]).
Eigen::Vector3d log_rotation(const Eigen::Matrix3d& r);

// The rotation nearest m in the Frobenius norm (the chordal mean when m is a sum of rotations).
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m);

}  // namespace affctx
