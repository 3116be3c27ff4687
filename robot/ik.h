// Inverse kinematics: joint angles that put the TCP at a target pose, by Ceres (Levenberg-Marquardt on an analytic
// Jacobian from robot/kinematics.h), from several seeds. Requires a valid ArmModel and a current q of dof() entries.
// Guarantees an honest IkResult: `reached` only when both errors are within tolerance, measured by FK afterwards;
// with respect_limits every returned q is within the joint limits (they are bounds of the solve).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "robot/arm_model.h"
#include "robot/kinematics.h"

namespace affctx::arm {

enum class IkMode {
  full_pose,               // position and the whole orientation
  position_only,           // the TCP origin only; orientation error reported 0
  free_approach_rotation,  // position and the approach axis (TCP z); any rotation about it is accepted
};

struct IkOptions {
  IkMode mode = IkMode::full_pose;
  double position_tolerance = 1e-3;                               // m
  double orientation_tolerance = 0.5 * 3.14159265358979 / 180.0;  // rad
  // Metres per radian of orientation residual. 0.1 makes the default tolerances weigh about the same
  // (0.5 degree * 0.1 m/rad = 0.87 mm), so neither half of the residual dominates the other near the solution.
  double orientation_weight = 0.1;
  // Seeds in order: the current q, the ready pose, then uniform random q within limits from a fixed-seed RNG.
  int max_seeds = 20;
  int max_iterations_per_seed = 50;
  // Joint limits as bounds of the solve (seeds are clamped into them). Off: solutions may leave the limits.
  bool respect_limits = true;
  // Off: stop at the first seed that reaches tolerance. On: try all max_seeds and return, among those that
  // reached, the one closest (Euclidean in joint space) to the current q.
  bool prefer_closest = false;
  std::uint32_t random_seed = 12;  // the same target and options always give the same result
};

struct IkResult {
  bool reached = false;
  // Reached: the solution. Not reached: the best seed's end point (least residual), so the caller sees how close.
  Eigen::VectorXd q;
  double position_error = 0.0;     // m, |p(q) - p_target|
  double orientation_error = 0.0;  // rad: angle of R_target^T R(q); approach-axis angle in free_approach_rotation
  double residual = 0.0;           // m, the weighted residual's norm left at q (see ik_residual)
  int seeds_tried = 0;
  int iterations = 0;  // Levenberg-Marquardt iterations, all seeds tried together
  std::string describe() const;  // one line: reached or not, errors in mm and degrees, seeds, iterations
};

IkResult solve_ik(const ArmModel& model, const Eigen::Isometry3d& base_from_tcp_target,
                  const Eigen::VectorXd& q_current, const IkOptions& options = {});

// The residual the solve drives to zero, and its Jacobian (6 x n) when `jacobian` is not null:
//   full_pose:              [p(q) - p_t; w * log(R_t^T R(q))]   (log: the rotation vector)
//   position_only:          [p(q) - p_t; 0]
//   free_approach_rotation: [p(q) - p_t; w * (z(q) - z_t)]      (z: the TCP approach axis)
// with w = options.orientation_weight. Exposed for tests and the benchmark.
Eigen::Matrix<double, 6, 1> ik_residual(const ArmModel& model, const Eigen::Isometry3d& base_from_tcp_target,
                                        const Eigen::VectorXd& q, const IkOptions& options, Jacobian* jacobian);

// The errors IkResult reports for q: position (m) and orientation (rad) as defined above.
void ik_errors(const ArmModel& model, const Eigen::Isometry3d& base_from_tcp_target, const Eigen::VectorXd& q,
               IkMode mode, double* position_error, double* orientation_error);

}  // namespace affctx::arm
