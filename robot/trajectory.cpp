#include "robot/trajectory.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "robot/kinematics.h"

namespace affctx::arm {
namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

std::string sample_name(const JointTrajectory& t, int k) {
  const std::string& label = t.samples[k].label;
  return "sample " + std::to_string(k) + (label.empty() ? "" : " (\"" + label + "\")");
}

}  // namespace

const char* gripper_state_name(GripperState state) { return state == GripperState::open ? "open" : "closed"; }

void time_parametrize(const ArmModel& model, JointTrajectory* trajectory, const TimingOptions& timing) {
  if (!(timing.velocity_scale > 0.0 && timing.velocity_scale <= 1.0))
    throw std::invalid_argument("time_parametrize: velocity_scale must be in (0, 1], got " +
                                std::to_string(timing.velocity_scale));
  if (!(timing.gripper_dwell >= 0.0)) throw std::invalid_argument("time_parametrize: gripper_dwell must be >= 0");
  auto& samples = trajectory->samples;
  if (samples.empty()) return;
  samples[0].time = 0.0;
  for (size_t k = 1; k < samples.size(); ++k) {
    double duration = 0.0;
    for (int j = 0; j < model.dof(); ++j)
      duration = std::max(duration, std::abs(samples[k].q[j] - samples[k - 1].q[j]) /
                                        (timing.velocity_scale * model.joints[j].max_velocity));
    if (samples[k].gripper != samples[k - 1].gripper) duration = std::max(duration, timing.gripper_dwell);
    samples[k].time = samples[k - 1].time + duration;
  }
}

std::optional<TrajectoryViolation> check_trajectory(const ArmModel& model, const JointTrajectory& trajectory,
                                                    const Eigen::VectorXd* q_current,
                                                    const GripperState* gripper_current) {
  const auto& s = trajectory.samples;
  auto violation = [](int sample, int joint, std::string message) {
    return std::optional<TrajectoryViolation>(TrajectoryViolation{sample, joint, std::move(message)});
  };
  if (s.empty()) return violation(-1, -1, "the trajectory has no samples");
  for (int k = 0; k < static_cast<int>(s.size()); ++k) {
    if (s[k].q.size() != model.dof())
      return violation(k, -1, sample_name(trajectory, k) + ": " + std::to_string(s[k].q.size()) +
                                  " joint angles for a " + std::to_string(model.dof()) + "-joint arm");
    if (!std::isfinite(s[k].time) || s[k].time < 0.0 || (k > 0 && s[k].time < s[k - 1].time))
      return violation(k, -1, sample_name(trajectory, k) + ": time " + format_fixed(s[k].time, 6) +
                                  " s is negative, not finite or earlier than the previous sample's");
    for (int j = 0; j < model.dof(); ++j) {
      const JointSpec& spec = model.joints[j];
      const double q = s[k].q[j];
      // 1e-9 rad of slack: IK bounds and interpolation land on a limit to rounding, not beyond it.
      if (!std::isfinite(q) || q < spec.lower - 1e-9 || q > spec.upper + 1e-9)
        return violation(k, j, sample_name(trajectory, k) + ": joint " + std::to_string(j + 1) + " at " +
                                   format_fixed(q, 4) + " rad is outside its limits [" + format_fixed(spec.lower, 4) + ", " +
                                   format_fixed(spec.upper, 4) + "]");
      if (k == 0) continue;
      const double dq = std::abs(q - s[k - 1].q[j]);
      const double dt = s[k].time - s[k - 1].time;
      if (dq > spec.max_velocity * dt * (1.0 + 1e-9) + 1e-12)
        return violation(k, j, sample_name(trajectory, k) + ": joint " + std::to_string(j + 1) + " moves " +
                                   format_fixed(dq, 5) + " rad in " + format_fixed(dt, 5) + " s, faster than its limit " +
                                   format_fixed(spec.max_velocity, 3) + " rad/s");
    }
  }
  if (q_current) {
    for (int j = 0; j < model.dof(); ++j)
      if (std::abs(s[0].q[j] - (*q_current)[j]) > 1e-6)
        return violation(0, j, "sample 0: joint " + std::to_string(j + 1) + " starts at " + format_fixed(s[0].q[j], 6) +
                                   " rad, but the arm is at " + format_fixed((*q_current)[j], 6) + " rad");
  }
  if (gripper_current && s[0].gripper != *gripper_current)
    return violation(0, -1, std::string("sample 0: the gripper starts ") + gripper_state_name(s[0].gripper) +
                                ", but it is " + gripper_state_name(*gripper_current));
  return std::nullopt;
}

PlannedPath plan_cartesian_path(const ArmModel& model, const Eigen::VectorXd& q_start, GripperState gripper_start,
                                const std::vector<Waypoint>& waypoints, const CartesianPathOptions& options) {
  if (!model.within_limits(q_start))
    throw std::invalid_argument("plan_cartesian_path: the start q is not " + std::to_string(model.dof()) +
                                " finite angles within the joint limits");
  if (!(options.position_step > 0.0) || !(options.rotation_step > 0.0) || !(options.max_joint_jump > 0.0))
    throw std::invalid_argument("plan_cartesian_path: position_step, rotation_step and max_joint_jump must be > 0");

  PlannedPath result;
  auto& samples = result.trajectory.samples;
  samples.push_back({0.0, q_start, gripper_start, "start"});
  Eigen::Isometry3d from = forward_kinematics(model, q_start);
  GripperState gripper = gripper_start;

  for (int w = 0; w < static_cast<int>(waypoints.size()); ++w) {
    const Waypoint& waypoint = waypoints[w];
    const Eigen::Isometry3d& to = waypoint.base_from_tcp;
    const std::string segment = "waypoint " + std::to_string(w) + (waypoint.label.empty() ? "" : " \"" + waypoint.label + "\"");
    if (!to.matrix().allFinite())
      throw std::invalid_argument("plan_cartesian_path: " + segment + " has a non-finite pose");
    const Eigen::Vector3d p0 = from.translation(), p1 = to.translation();
    const Eigen::Quaterniond r0(from.linear()), r1(to.linear());
    const double angle = r0.angularDistance(r1);
    const int steps = std::max(
        {1, static_cast<int>(std::ceil((p1 - p0).norm() / options.position_step - 1e-9)),
         static_cast<int>(std::ceil(angle / options.rotation_step - 1e-9))});
    for (int s = 1; s <= steps; ++s) {
      const double f = static_cast<double>(s) / steps;
      Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
      target.translation() = p0 + f * (p1 - p0);
      target.linear() = r0.slerp(f, r1).toRotationMatrix();
      const Eigen::VectorXd& previous = samples.back().q;
      const IkResult ik = solve_ik(model, target, previous, options.ik);
      if (!ik.reached) {
        PathFailure failure{w, waypoint.label, s, -1, ik.position_error, ik.orientation_error, ""};
        failure.message = segment + ": sample " + std::to_string(s) + " of " + std::to_string(steps) +
                          " cannot be reached from the previous sample: IK " + ik.describe();
        result.failure = failure;
        time_parametrize(model, &result.trajectory, options.timing);
        return result;
      }
      Eigen::Index joint = 0;
      const double jump = (ik.q - previous).cwiseAbs().maxCoeff(&joint);
      if (jump > options.max_joint_jump) {
        PathFailure failure{w, waypoint.label, s, static_cast<int>(joint), 0.0, 0.0, ""};
        failure.message = segment + ": sample " + std::to_string(s) + " of " + std::to_string(steps) + ": joint " +
                          std::to_string(joint + 1) + " jumps " + format_fixed(jump, 3) + " rad (" + format_fixed(jump * kDeg, 1) +
                          " deg), above the limit " + format_fixed(options.max_joint_jump, 3) +
                          " rad: the path passes a singularity or a joint limit";
        result.failure = failure;
        time_parametrize(model, &result.trajectory, options.timing);
        return result;
      }
      samples.push_back({0.0, ik.q, gripper, waypoint.label});
    }
    if (waypoint.gripper != GripperEvent::none) {
      const GripperState wanted = waypoint.gripper == GripperEvent::close ? GripperState::closed : GripperState::open;
      if (wanted != gripper) {
        gripper = wanted;
        samples.push_back({0.0, samples.back().q, gripper, waypoint.label});
      }
    }
    from = to;
  }
  time_parametrize(model, &result.trajectory, options.timing);
  result.ok = true;
  return result;
}

JointTrajectory plan_joint_move(const ArmModel& model, const Eigen::VectorXd& q_from, const Eigen::VectorXd& q_to,
                                GripperState gripper, double max_joint_step, const TimingOptions& timing,
                                const std::string& label) {
  if (!model.within_limits(q_from))
    throw std::invalid_argument("plan_joint_move: the start q is not within the joint limits of " + model.name);
  if (!model.within_limits(q_to))
    throw std::invalid_argument("plan_joint_move: the goal q is not within the joint limits of " + model.name);
  if (!(max_joint_step > 0.0)) throw std::invalid_argument("plan_joint_move: max_joint_step must be > 0");
  const double largest = (q_to - q_from).cwiseAbs().maxCoeff();
  const int steps = std::max(1, static_cast<int>(std::ceil(largest / max_joint_step - 1e-9)));
  JointTrajectory t;
  t.samples.push_back({0.0, q_from, gripper, label});
  for (int s = 1; s <= steps; ++s) {
    const double f = static_cast<double>(s) / steps;
    // Limits are a box, so every point of the straight line between two points inside stays inside.
    t.samples.push_back({0.0, s == steps ? q_to : Eigen::VectorXd(q_from + f * (q_to - q_from)), gripper, label});
  }
  time_parametrize(model, &t, timing);
  return t;
}

}  // namespace affctx::arm
