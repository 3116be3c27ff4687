#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <random>

#include "robot/kinematics.h"
#include "arm_test_util.h"

namespace affctx::arm {
namespace {

using testing::kPi;

// The Panda's TCP written out independently of arm/: elementary 4x4 matrices multiplied in Craig's order
// RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(q_i) TransZ(d_i), the table copied from Franka's documentation.
Eigen::Matrix4d rot_x(double t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(1, 1) = std::cos(t), m(1, 2) = -std::sin(t), m(2, 1) = std::sin(t), m(2, 2) = std::cos(t);
  return m;
}
Eigen::Matrix4d rot_z(double t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = std::cos(t), m(0, 1) = -std::sin(t), m(1, 0) = std::sin(t), m(1, 1) = std::cos(t);
  return m;
}
Eigen::Matrix4d trans(double x, double y, double z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 3) = x, m(1, 3) = y, m(2, 3) = z;
  return m;
}

Eigen::Matrix4d panda_tcp_by_hand(const Eigen::VectorXd& q) {
  const double a[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
  const double d[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  const double alpha[7] = {0, -kPi / 2, kPi / 2, kPi / 2, -kPi / 2, kPi / 2, kPi / 2};
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 7; ++i) t = t * rot_x(alpha[i]) * trans(a[i], 0, 0) * rot_z(q[i]) * trans(0, 0, d[i]);
  t = t * trans(0, 0, 0.107);                       // flange
  t = t * trans(0, 0, 0.1034) * rot_z(-kPi / 4);    // Franka hand TCP
  return t;
}

TEST(Kinematics, PandaReadyPoseMatchesTheHandWrittenChain) {
  const ArmModel m = panda();
  const Eigen::Isometry3d tcp = forward_kinematics(m, m.ready);
  EXPECT_LT((tcp.matrix() - panda_tcp_by_hand(m.ready)).cwiseAbs().maxCoeff(), 1e-12);
  // The ready pose: hand straight down in the x-z plane, about 0.31 m in front of the base and 0.49 m up.
  EXPECT_NEAR(tcp.translation().x(), 0.3069, 1e-3);
  EXPECT_NEAR(tcp.translation().y(), 0.0, 1e-9);
  EXPECT_NEAR(tcp.translation().z(), 0.4869, 1e-3);
  EXPECT_NEAR(tcp.linear().col(2).z(), -1.0, 1e-9) << "approach axis points down";
  // Fingers close along the base y axis at the ready pose (q7 = pi/4 undoes the tool's -pi/4).
  EXPECT_NEAR(std::abs(tcp.linear().col(1).y()), 1.0, 1e-9);
}

TEST(Kinematics, PandaRandomConfigurationsMatchTheHandWrittenChain) {
  const ArmModel m = panda();
  std::mt19937 rng(1);
  for (int k = 0; k < 200; ++k) {
    const Eigen::VectorXd q = testing::random_q(m, rng);
    const Eigen::Matrix4d got = forward_kinematics(m, q).matrix();
    EXPECT_LT((got - panda_tcp_by_hand(q)).cwiseAbs().maxCoeff(), 1e-12) << "configuration " << k;
  }
}

TEST(Kinematics, LinkFramesEndAtFlangeAndTcp) {
  const ArmModel m = panda();
  std::mt19937 rng(2);
  const Eigen::VectorXd q = testing::random_q(m, rng);
  const auto frames = link_frames(m, q);
  ASSERT_EQ(frames.size(), 9u);
  EXPECT_TRUE(frames.back().isApprox(forward_kinematics(m, q), 1e-12));
  // The flange is 0.1034 m behind the TCP along the approach axis.
  const Eigen::Vector3d back = frames[8].translation() - 0.1034 * frames[8].linear().col(2);
  EXPECT_LT((frames[7].translation() - back).norm(), 1e-12);
  // Joint 1's frame: turned by q1 about the base z, 0.333 m up.
  EXPECT_NEAR(frames[0].translation().z(), 0.333, 1e-12);
  EXPECT_NEAR(std::atan2(frames[0].linear()(1, 0), frames[0].linear()(0, 0)), q[0], 1e-12);
}

// Central differences of FK: linear part from positions, angular part from log(R(q+h) R(q-h)^T) / 2h.
Jacobian numeric_jacobian(const ArmModel& m, const Eigen::VectorXd& q, double h) {
  Jacobian j(6, m.dof());
  for (int i = 0; i < m.dof(); ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    const Eigen::Isometry3d tp = forward_kinematics(m, qp), tm = forward_kinematics(m, qm);
    j.block<3, 1>(0, i) = (tp.translation() - tm.translation()) / (2 * h);
    const Eigen::AngleAxisd aa(tp.linear() * tm.linear().transpose());
    j.block<3, 1>(3, i) = aa.axis() * aa.angle() / (2 * h);
  }
  return j;
}

TEST(Kinematics, JacobianMatchesCentralDifferences) {
  const ArmModel m = panda();
  std::mt19937 rng(3);
  for (int k = 0; k < 50; ++k) {
    const Eigen::VectorXd q = testing::random_q(m, rng);
    const Jacobian analytic = geometric_jacobian(m, q);
    ASSERT_EQ(analytic.cols(), 7);
    const Jacobian numeric = numeric_jacobian(m, q, 1e-6);
    EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-8) << "configuration " << k;
  }
  // And the pose returned alongside the Jacobian is the FK pose.
  const Eigen::VectorXd q = testing::random_q(m, rng);
  Jacobian j;
  EXPECT_TRUE(tcp_pose_and_jacobian(m, q, &j).isApprox(forward_kinematics(m, q), 1e-15));
}

TEST(Kinematics, AnyDofCount) {
  // A planar 3R arm (links 0.4, 0.3, flange 0.2 along x), where FK has a closed form.
  const ArmModel m = parse_arm_model(YAML::Load(R"(
arm:
  name: planar3
  joints:
    - {a: 0.0, d: 0.0, alpha: 0.0, limits: [-3, 3], max_velocity: 1}
    - {a: 0.4, d: 0.0, alpha: 0.0, limits: [-3, 3], max_velocity: 1}
    - {a: 0.3, d: 0.0, alpha: 0.0, limits: [-3, 3], max_velocity: 1}
  flange: {a: 0.2, d: 0.0, alpha: 0.0}
  tool: {translation: [0, 0, 0], rpy: [0, 0, 0]}
  ready: [0.1, 0.2, 0.3]
)")["arm"], "planar.yaml");
  std::mt19937 rng(4);
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = testing::random_q(m, rng);
    const double s1 = q[0], s12 = q[0] + q[1], s123 = q[0] + q[1] + q[2];
    const Eigen::Isometry3d t = forward_kinematics(m, q);
    EXPECT_NEAR(t.translation().x(), 0.4 * std::cos(s1) + 0.3 * std::cos(s12) + 0.2 * std::cos(s123), 1e-12);
    EXPECT_NEAR(t.translation().y(), 0.4 * std::sin(s1) + 0.3 * std::sin(s12) + 0.2 * std::sin(s123), 1e-12);
    EXPECT_NEAR(t.translation().z(), 0.0, 1e-12);
    const Jacobian j = geometric_jacobian(m, q);
    ASSERT_EQ(j.cols(), 3);
    EXPECT_LT((j - numeric_jacobian(m, q, 1e-6)).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_NEAR(j(5, 0), 1.0, 1e-12);  // every joint turns about the base z
  }
}

TEST(Kinematics, WrongJointCountIsRejected) {
  EXPECT_THROW(forward_kinematics(panda(), Eigen::VectorXd::Zero(6)), std::invalid_argument);
  EXPECT_THROW(geometric_jacobian(panda(), Eigen::VectorXd::Zero(8)), std::invalid_argument);
}

}  // namespace
}  // namespace affctx::arm
