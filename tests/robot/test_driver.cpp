#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "robot/driver.h"
#include "robot/kinematics.h"
#include "arm_test_util.h"

namespace affctx::arm {
namespace {

using testing::kDeg;

using testing::moved;

TEST(SimulatedArm, RefusesAJointLimitViolationAndDoesNotMove) {
  const ArmModel m = panda();
  SimulatedArm arm(m, m.ready);
  JointTrajectory t = plan_joint_move(m, m.ready, m.ready + Eigen::VectorXd::Constant(7, 0.2), GripperState::open);
  t.samples[3].q[3] = 0.1;  // joint 4's upper limit is -0.0698
  const ExecutionResult r = arm.execute(t);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.sample, 3);
  EXPECT_EQ(r.joint, 3);
  EXPECT_NE(r.error.find("sample 3"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("joint 4"), std::string::npos) << r.error;
  EXPECT_EQ(arm.current_joints(), m.ready);
  EXPECT_EQ(arm.log().size(), 1u);
}

TEST(SimulatedArm, RefusesAVelocityViolationAndAWrongStart) {
  const ArmModel m = panda();
  SimulatedArm arm(m, m.ready);
  JointTrajectory t = plan_joint_move(m, m.ready, m.ready + Eigen::VectorXd::Constant(7, 0.2), GripperState::open);
  JointTrajectory rushed = t;
  for (auto& s : rushed.samples) s.time *= 0.3;  // planned at half the limit: 0.3 of the time is 1.67x too fast
  const ExecutionResult fast = arm.execute(rushed);
  EXPECT_FALSE(fast.ok);
  EXPECT_EQ(fast.sample, 1);
  EXPECT_NE(fast.error.find("faster than its limit"), std::string::npos) << fast.error;

  JointTrajectory elsewhere = plan_joint_move(m, m.ready + Eigen::VectorXd::Constant(7, 0.1),
                                              m.ready + Eigen::VectorXd::Constant(7, 0.2), GripperState::open);
  const ExecutionResult start = arm.execute(elsewhere);
  EXPECT_FALSE(start.ok);
  EXPECT_EQ(start.sample, 0);
  EXPECT_NE(start.error.find("but the arm is at"), std::string::npos) << start.error;

  EXPECT_TRUE(arm.execute(t).ok);
  EXPECT_EQ(arm.current_joints(), t.samples.back().q);
  EXPECT_EQ(arm.log().size(), t.samples.size());
}

TEST(SimulatedArm, CarriesAGraspedObjectRigidlyAndReleasesIt) {
  const ArmModel m = panda();
  SimulatedArm arm(m, m.ready);
  const Eigen::Isometry3d ready = forward_kinematics(m, m.ready);
  const Eigen::Isometry3d grasp = moved(ready, {0.1, 0.05, -0.3});
  // A cup standing upright 2 cm below the TCP at the grasp, turned about the vertical.
  Eigen::Isometry3d cup = Eigen::Isometry3d::Identity();
  cup.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  cup.translation() = grasp.translation() + Eigen::Vector3d(0, 0, -0.02);
  arm.place_object("cup", cup);
  arm.grasp_on_close("cup", cup);
  const std::vector<Waypoint> waypoints = {{moved(grasp, {0, 0, 0.1}), GripperEvent::none, "above"},
                                           {grasp, GripperEvent::close, "close"},
                                           {moved(grasp, {0, 0, 0.15}), GripperEvent::none, "lift"},
                                           {moved(grasp, {-0.1, 0.2, 0.15}), GripperEvent::open, "place"}};
  const PlannedPath path = plan_cartesian_path(m, m.ready, GripperState::open, waypoints);
  ASSERT_TRUE(path.ok) << path.failure->message;
  ASSERT_TRUE(arm.execute(path.trajectory).ok);

  const Eigen::Isometry3d tcp_from_cup = grasp.inverse() * cup;
  int held_samples = 0;
  for (size_t k = 0; k < arm.log().size(); ++k) {
    const ExecutedSample& s = arm.log()[k];
    const auto held = arm.held_object_pose(static_cast<int>(k));
    if (s.label == "lift" || (s.label == "place" && s.gripper == GripperState::closed)) {
      ASSERT_TRUE(held.has_value()) << "sample " << k;
      ++held_samples;
      // Rigid: the cup keeps its grasp offset (up to the IK's tolerance at the grasp sample).
      const Eigen::Isometry3d offset = s.base_from_tcp.inverse() * *held;
      EXPECT_LT((offset.translation() - tcp_from_cup.translation()).norm(), 1.5e-3) << "sample " << k;
      EXPECT_LT(testing::rotation_angle(offset.linear(), tcp_from_cup.linear()), 0.5 * kDeg) << "sample " << k;
    }
    if (s.label == "above") {
      EXPECT_FALSE(held.has_value()) << "sample " << k;
    }
  }
  EXPECT_GT(held_samples, 10);
  // Released at the place waypoint: the cup is free again, 15 cm higher and moved by (-0.1, 0.2).
  EXPECT_FALSE(arm.held_object().has_value());
  EXPECT_EQ(arm.gripper(), GripperState::open);
  const Eigen::Isometry3d placed = arm.object_pose("cup");
  EXPECT_LT((placed.translation() - (cup.translation() + Eigen::Vector3d(-0.1, 0.2, 0.15))).norm(), 2e-3);
  EXPECT_LT(testing::rotation_angle(placed.linear(), cup.linear()), 0.5 * kDeg);
  // Moving on does not move the released cup.
  const JointTrajectory home = plan_joint_move(m, arm.current_joints(), m.ready, GripperState::open);
  ASSERT_TRUE(arm.execute(home).ok);
  EXPECT_TRUE(arm.object_pose("cup").isApprox(placed, 1e-15));
}

TEST(SimulatedArm, AttachNeedsAClosedGripper) {
  const ArmModel m = panda();
  SimulatedArm open_arm(m, m.ready, GripperState::open);
  EXPECT_THROW(open_arm.attach("box", Eigen::Isometry3d::Identity()), std::logic_error);
  SimulatedArm closed_arm(m, m.ready, GripperState::closed);
  Eigen::Isometry3d box = forward_kinematics(m, m.ready);
  closed_arm.attach("box", box);
  ASSERT_EQ(closed_arm.held_object(), std::optional<std::string>("box"));
  const JointTrajectory t =
      plan_joint_move(m, m.ready, m.ready + Eigen::VectorXd::Constant(7, 0.3), GripperState::closed);
  ASSERT_TRUE(closed_arm.execute(t).ok);
  EXPECT_TRUE(closed_arm.object_pose("box").isApprox(closed_arm.tcp_pose(), 1e-12));
  EXPECT_THROW(closed_arm.object_pose("ghost"), std::out_of_range);
}

class Writer : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("affctx_writer_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(Writer, OutputParsesBackAsTheExecutedProgram) {
  const ArmModel m = panda();
  TrajectoryWriter writer(m, dir_ / "program.jsonl", m.ready);
  const JointTrajectory first =
      plan_joint_move(m, m.ready, m.ready + Eigen::VectorXd::Constant(7, 0.2), GripperState::open, 0.05, {}, "out");
  ASSERT_TRUE(writer.execute(first).ok);
  JointTrajectory second = plan_joint_move(m, writer.current_joints(), m.ready, GripperState::open, 0.05, {}, "back");
  second.samples.push_back(second.samples.back());
  second.samples.back().gripper = GripperState::closed;
  time_parametrize(m, &second);
  ASSERT_TRUE(writer.execute(second).ok);
  EXPECT_EQ(writer.gripper(), GripperState::closed);

  const JointTrajectory back = read_trajectory_lines(dir_ / "program.jsonl");
  ASSERT_EQ(back.samples.size(), first.samples.size() + second.samples.size() - 1);
  for (size_t k = 0; k < first.samples.size(); ++k) {
    EXPECT_EQ(back.samples[k].q, first.samples[k].q);  // doubles round-trip exactly
    EXPECT_EQ(back.samples[k].time, first.samples[k].time);
    EXPECT_EQ(back.samples[k].label, "out");
  }
  const size_t offset = first.samples.size() - 1;
  for (size_t k = 1; k < second.samples.size(); ++k) {
    EXPECT_EQ(back.samples[offset + k].q, second.samples[k].q);
    EXPECT_NEAR(back.samples[offset + k].time, first.duration() + second.samples[k].time, 1e-12);
  }
  EXPECT_EQ(back.samples.back().gripper, GripperState::closed);
  // What was written is itself a valid trajectory from the start pose.
  EXPECT_FALSE(check_trajectory(m, back, &m.ready).has_value());
}

TEST_F(Writer, RefusalWritesNothingAndBadLinesNameTheLine) {
  const ArmModel m = panda();
  TrajectoryWriter writer(m, dir_ / "refused.jsonl", m.ready);
  JointTrajectory t = plan_joint_move(m, m.ready, m.ready + Eigen::VectorXd::Constant(7, 0.2), GripperState::open);
  t.samples[2].q[0] = 5.0;
  const ExecutionResult r = writer.execute(t);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.joint, 0);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "refused.jsonl"));

  std::ofstream(dir_ / "bad.jsonl") << "{\"time\": 0, \"joints\": [0], \"gripper\": \"open\"}\n{\"time\": 1}\n";
  try {
    read_trajectory_lines(dir_ / "bad.jsonl");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bad.jsonl:2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace affctx::arm
