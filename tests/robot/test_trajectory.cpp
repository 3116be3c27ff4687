#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "robot/kinematics.h"
#include "robot/trajectory.h"
#include "arm_test_util.h"

namespace affctx::arm {
namespace {

using testing::kDeg;

using testing::moved;

// A pick from above: from the ready pose to 10 cm above a point, down, close, lift.
std::vector<Waypoint> pick(const ArmModel& m) {
  const Eigen::Isometry3d ready = forward_kinematics(m, m.ready);
  const Eigen::Isometry3d grasp = moved(ready, {0.15, 0.1, -0.35});
  // Turn the hand 30 degrees about its approach axis on the way, so orientation is interpolated too.
  const Eigen::Isometry3d turned = grasp * Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitZ());
  return {{moved(turned, {0, 0, 0.1}), GripperEvent::none, "above"},
          {turned, GripperEvent::none, "descend"},
          {turned, GripperEvent::close, "close"},
          {moved(turned, {0, 0, 0.15}), GripperEvent::none, "lift"}};
}

void expect_continuous_and_within_velocity(const ArmModel& m, const JointTrajectory& t, double max_jump,
                                           double velocity_scale) {
  ASSERT_GE(t.samples.size(), 2u);
  for (size_t k = 1; k < t.samples.size(); ++k) {
    const Eigen::VectorXd dq = t.samples[k].q - t.samples[k - 1].q;
    EXPECT_LE(dq.cwiseAbs().maxCoeff(), max_jump) << "sample " << k;
    const double dt = t.samples[k].time - t.samples[k - 1].time;
    ASSERT_GE(dt, 0.0);
    for (int j = 0; j < m.dof(); ++j)
      EXPECT_LE(std::abs(dq[j]), velocity_scale * m.joints[j].max_velocity * dt * (1 + 1e-12) + 1e-15)
          << "sample " << k << " joint " << j;
    EXPECT_TRUE(m.within_limits(t.samples[k].q, 1e-12)) << "sample " << k;
  }
}

TEST(Trajectory, PickPathIsContinuousWithinVelocityLimitsAndClosesAtTheWaypoint) {
  const ArmModel m = panda();
  CartesianPathOptions options;
  const PlannedPath path = plan_cartesian_path(m, m.ready, GripperState::open, pick(m), options);
  ASSERT_TRUE(path.ok) << path.failure->message;
  const auto& s = path.trajectory.samples;
  expect_continuous_and_within_velocity(m, path.trajectory, options.max_joint_jump, options.timing.velocity_scale);
  EXPECT_FALSE(check_trajectory(m, path.trajectory).has_value());
  // The gripper changes once, standing still, for the dwell, at the "close" waypoint.
  int changes = 0;
  for (size_t k = 1; k < s.size(); ++k) {
    if (s[k].gripper == s[k - 1].gripper) continue;
    ++changes;
    EXPECT_EQ(s[k].gripper, GripperState::closed);
    EXPECT_EQ(s[k].label, "close");
    EXPECT_EQ(s[k].q, s[k - 1].q);
    EXPECT_NEAR(s[k].time - s[k - 1].time, options.timing.gripper_dwell, 1e-12);
  }
  EXPECT_EQ(changes, 1);
  EXPECT_EQ(s.back().gripper, GripperState::closed);
  EXPECT_EQ(s.back().label, "lift");
  // Ends at the last waypoint.
  const Eigen::Isometry3d end = forward_kinematics(m, s.back().q);
  EXPECT_LE((end.translation() - pick(m).back().base_from_tcp.translation()).norm(), 1e-3);
  EXPECT_GT(path.trajectory.duration(), options.timing.gripper_dwell);
}

TEST(Trajectory, StraightLineStaysOnTheLine) {
  const ArmModel m = panda();
  const Eigen::Isometry3d start = forward_kinematics(m, m.ready);
  const Eigen::Vector3d a = start.translation(), b = a + Eigen::Vector3d(0.2, -0.25, -0.15);
  const PlannedPath path =
      plan_cartesian_path(m, m.ready, GripperState::open, {{moved(start, b - a), GripperEvent::none, "line"}});
  ASSERT_TRUE(path.ok) << path.failure->message;
  const auto& s = path.trajectory.samples;
  EXPECT_GE(s.size(), static_cast<size_t>((b - a).norm() / 0.005));
  auto distance_to_line = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d u = (b - a).normalized();
    return ((p - a) - (p - a).dot(u) * u).norm();
  };
  double worst = 0.0;
  for (size_t k = 0; k < s.size(); ++k) {
    const Eigen::Isometry3d pose = forward_kinematics(m, s[k].q);
    worst = std::max(worst, distance_to_line(pose.translation()));
    EXPECT_LE(testing::rotation_angle(pose.linear(), start.linear()), 0.5 * kDeg) << "sample " << k;
    // Between samples a driver interpolates joints linearly: the TCP stays near the line there too.
    if (k > 0) {
      const Eigen::VectorXd mid = 0.5 * (s[k].q + s[k - 1].q);
      worst = std::max(worst, distance_to_line(forward_kinematics(m, mid).translation()));
    }
  }
  EXPECT_LE(worst, 1e-3);
  // Progress along the line is monotonic.
  for (size_t k = 1; k < s.size(); ++k) {
    const double before = (forward_kinematics(m, s[k - 1].q).translation() - a).dot(b - a);
    const double after = (forward_kinematics(m, s[k].q).translation() - a).dot(b - a);
    EXPECT_GT(after, before) << "sample " << k;
  }
}

TEST(Trajectory, UnreachableWaypointNamesTheSegment) {
  const ArmModel m = panda();
  std::vector<Waypoint> waypoints = pick(m);
  waypoints[1].base_from_tcp.translation() += Eigen::Vector3d(2.0, 0.0, 0.0);
  const PlannedPath path = plan_cartesian_path(m, m.ready, GripperState::open, waypoints);
  ASSERT_FALSE(path.ok);
  ASSERT_TRUE(path.failure.has_value());
  EXPECT_EQ(path.failure->waypoint, 1);
  EXPECT_EQ(path.failure->label, "descend");
  EXPECT_EQ(path.failure->joint, -1);
  EXPECT_GT(path.failure->position_error, 0.0);
  EXPECT_NE(path.failure->message.find("waypoint 1 \"descend\""), std::string::npos) << path.failure->message;
  EXPECT_NE(path.failure->message.find("not reached"), std::string::npos) << path.failure->message;
  // What was planned up to there is kept: the whole first segment and part of the second.
  EXPECT_GT(path.trajectory.samples.size(), 2u);
}

TEST(Trajectory, JointJumpAboveTheThresholdFails) {
  const ArmModel m = panda();
  CartesianPathOptions options;
  options.max_joint_jump = 1e-4;
  const PlannedPath path = plan_cartesian_path(m, m.ready, GripperState::open, pick(m), options);
  ASSERT_FALSE(path.ok);
  EXPECT_EQ(path.failure->waypoint, 0);
  EXPECT_EQ(path.failure->sample, 1);
  EXPECT_GE(path.failure->joint, 0);
  EXPECT_NE(path.failure->message.find("jumps"), std::string::npos);
  EXPECT_NE(path.failure->message.find("\"above\""), std::string::npos);
}

TEST(Trajectory, JointMoveIsStraightAndTimedByTheSlowestJoint) {
  const ArmModel m = panda();
  std::mt19937 rng(3);
  const Eigen::VectorXd goal = testing::random_q(m, rng);
  TimingOptions timing;
  const JointTrajectory t = plan_joint_move(m, m.ready, goal, GripperState::open, 0.05, timing, "to goal");
  EXPECT_EQ(t.samples.front().q, m.ready);
  EXPECT_EQ(t.samples.back().q, goal);
  expect_continuous_and_within_velocity(m, t, 0.05 + 1e-12, timing.velocity_scale);
  // Every step is as long as its slowest joint needs at velocity_scale of its limit.
  double expected = 0.0;
  for (int j = 0; j < 7; ++j)
    expected = std::max(expected, std::abs(goal[j] - m.ready[j]) / (timing.velocity_scale * m.joints[j].max_velocity));
  EXPECT_NEAR(t.duration(), expected, 1e-9);
  EXPECT_THROW(plan_joint_move(m, m.ready, Eigen::VectorXd::Zero(7), GripperState::open), std::invalid_argument);
}

TEST(Trajectory, CheckTrajectoryNamesSampleAndJoint) {
  const ArmModel m = panda();
  JointTrajectory t = plan_joint_move(m, m.ready, m.ready + Eigen::VectorXd::Constant(7, 0.1), GripperState::open);
  EXPECT_FALSE(check_trajectory(m, t).has_value());
  JointTrajectory fast = t;
  fast.samples[2].time = fast.samples[1].time + 1e-4;
  const auto v = check_trajectory(m, fast);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->sample, 2);
  EXPECT_NE(v->message.find("faster than its limit"), std::string::npos) << v->message;
  JointTrajectory beyond = t;
  beyond.samples[1].q[5] = 3.9;
  const auto w = check_trajectory(m, beyond);
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(w->sample, 1);
  EXPECT_EQ(w->joint, 5);
  EXPECT_NE(w->message.find("joint 6 at 3.9000 rad is outside its limits"), std::string::npos) << w->message;
}

}  // namespace
}  // namespace affctx::arm
