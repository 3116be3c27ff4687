// Joint trajectories for the arm: a Cartesian path through TCP waypoints (straight lines in position, slerp in
// orientation, every sample solved by IK from the previous one), a joint-space move, and the time parametrisation
// under the joint velocity limits that both use. Requires a valid ArmModel and a start q within its limits.
// Guarantees a trajectory that check_trajectory() accepts, or an honest failure naming the waypoint and why.
// No acceleration limits: a real driver must smooth the steps (the Panda's controller needs continuous ones).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "robot/arm_model.h"
#include "robot/ik.h"

namespace affctx::arm {

enum class GripperState { open, closed };
enum class GripperEvent { none, open, close };

const char* gripper_state_name(GripperState state);  // "open", "closed"

struct Waypoint {
  Eigen::Isometry3d base_from_tcp = Eigen::Isometry3d::Identity();
  GripperEvent gripper = GripperEvent::none;  // done on arrival, standing still for TimingOptions::gripper_dwell
  std::string label;  // names the segment that ends here ("above", "descend", "close"), in samples and failures
};

// The gripper state holds from the sample's time on; a change happens at a sample whose q equals the previous.
struct TrajectorySample {
  double time = 0.0;  // s since the trajectory's start
  Eigen::VectorXd q;
  GripperState gripper = GripperState::open;
  std::string label;
};

struct JointTrajectory {
  std::vector<TrajectorySample> samples;
  double duration() const { return samples.empty() ? 0.0 : samples.back().time; }
};

struct TimingOptions {
  double velocity_scale = 0.5;  // safety factor: the fraction of each joint's max velocity a step may use
  double gripper_dwell = 0.5;   // s standing still for each gripper change
};

// Sets every sample's time: step k takes max_j |q_k,j - q_k-1,j| / (velocity_scale * vmax_j), or gripper_dwell when
// the gripper changes at k (whichever is longer). The first sample keeps time 0.
void time_parametrize(const ArmModel& model, JointTrajectory* trajectory, const TimingOptions& timing = {});

struct CartesianPathOptions {
  double position_step = 0.005;                         // m between samples along a segment
  double rotation_step = 2.0 * 3.14159265358979 / 180.0;  // rad between samples along a segment
  double max_joint_jump = 0.2;  // rad: a larger change of any joint between samples fails the path (a flip)
  // Every sample is solved from the previous sample's q. One seed by default: another seed would land on another
  // branch of the redundancy, which the jump check would refuse anyway.
  IkOptions ik = [] {
    IkOptions o;
    o.max_seeds = 1;
    return o;
  }();
  TimingOptions timing;
};

struct PathFailure {
  int waypoint = -1;  // index of the waypoint whose segment failed
  std::string label;  // that waypoint's label
  int sample = -1;    // 1-based sample along the segment
  int joint = -1;     // the joint that jumped, or -1 when IK did not reach
  double position_error = 0.0;     // m, IK residual left at the failing sample (0 for a jump)
  double orientation_error = 0.0;  // rad
  std::string message;
};

struct PlannedPath {
  bool ok = false;
  // The whole path when ok; the samples planned before the failure otherwise (timed, for inspection).
  JointTrajectory trajectory;
  std::optional<PathFailure> failure;
};

// The path from the TCP pose at q_start through every waypoint in order. Throws std::invalid_argument for a bad
// start or options; an unreachable or discontinuous path is a failure in the result, not an exception.
PlannedPath plan_cartesian_path(const ArmModel& model, const Eigen::VectorXd& q_start, GripperState gripper_start,
                                const std::vector<Waypoint>& waypoints, const CartesianPathOptions& options = {});

// A straight line in joint space from q_from to q_to (both within limits, else std::invalid_argument), in steps of
// at most max_joint_step rad on any joint, timed by time_parametrize.
JointTrajectory plan_joint_move(const ArmModel& model, const Eigen::VectorXd& q_from, const Eigen::VectorXd& q_to,
                                GripperState gripper, double max_joint_step = 0.05, const TimingOptions& timing = {},
                                const std::string& label = "joint move");

struct TrajectoryViolation {
  int sample = -1;
  int joint = -1;  // -1 when the problem is not one joint's (time, size, gripper)
  std::string message;  // names the sample (and its label) and the joint
};

// What a driver checks before moving: samples of dof() finite angles within limits, times starting at >= 0 and
// non-decreasing, every joint's speed |dq|/dt within its max velocity (a change in zero time is infinitely fast), and
// when `q_current` is given the first sample at q_current (to 1e-6 rad) with the gripper in `gripper_current`.
std::optional<TrajectoryViolation> check_trajectory(const ArmModel& model, const JointTrajectory& trajectory,
                                                    const Eigen::VectorXd* q_current = nullptr,
                                                    const GripperState* gripper_current = nullptr);

}  // namespace affctx::arm
