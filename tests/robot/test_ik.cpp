#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "robot/ik.h"
#include "robot/kinematics.h"
#include "arm_test_util.h"

namespace affctx::arm {
namespace {

using testing::kDeg;

TEST(Ik, RoundTripsOverRandomReachablePoses) {
  const ArmModel m = panda();
  std::mt19937 rng(7);
  const int trials = 300;
  int reached = 0, seeds = 0;
  double worst_position = 0.0, worst_orientation = 0.0;
  for (int k = 0; k < trials; ++k) {
    const Eigen::Isometry3d target = forward_kinematics(m, testing::random_q(m, rng));
    const IkResult r = solve_ik(m, target, m.ready);  // seeded from the ready pose, never from the true angles
    ASSERT_EQ(r.q.size(), 7);
    EXPECT_TRUE(m.within_limits(r.q)) << "pose " << k;
    EXPECT_GE(r.seeds_tried, 1);
    if (!r.reached) continue;
    ++reached;
    seeds += r.seeds_tried;
    // Measured here again by FK, not trusted from the result.
    const Eigen::Isometry3d got = forward_kinematics(m, r.q);
    const double position = (got.translation() - target.translation()).norm();
    const double orientation = testing::rotation_angle(got.linear(), target.linear());
    EXPECT_LE(position, 1e-3) << "pose " << k;
    EXPECT_LE(orientation, 0.5 * kDeg) << "pose " << k;
    EXPECT_NEAR(position, r.position_error, 1e-12);
    worst_position = std::max(worst_position, position);
    worst_orientation = std::max(worst_orientation, orientation);
  }
  const double rate = static_cast<double>(reached) / trials;
  std::cout << "IK reached " << reached << "/" << trials << " (" << 100.0 * rate << "%), mean seeds "
            << static_cast<double>(seeds) / std::max(reached, 1) << ", worst " << worst_position * 1e3 << " mm, "
            << worst_orientation / kDeg << " deg\n";
  EXPECT_GE(rate, 0.98);
}

TEST(Ik, UnreachablePoseIsReportedWithItsResidual) {
  const ArmModel m = panda();
  Eigen::Isometry3d target = forward_kinematics(m, m.ready);
  target.translation() += Eigen::Vector3d(2.0, 0.0, 0.0);
  IkOptions options;
  options.max_seeds = 4;
  const IkResult r = solve_ik(m, target, m.ready, options);
  EXPECT_FALSE(r.reached);
  EXPECT_EQ(r.seeds_tried, 4);
  EXPECT_GT(r.iterations, 0);
  // The Panda reaches about 0.86 m from joint 2: a target 2 m beyond the ready TCP stays more than 1 m away.
  EXPECT_GT(r.position_error, 1.0);
  EXPECT_GT(r.residual, 1.0);
  EXPECT_TRUE(m.within_limits(r.q));
  // The best effort points at the target: q's TCP is nearer than the ready pose's.
  EXPECT_LT(r.position_error, 2.0);
  EXPECT_NE(r.describe().find("not reached"), std::string::npos);
}

TEST(Ik, SameInputsGiveTheSameAnswer) {
  const ArmModel m = panda();
  std::mt19937 rng(8);
  const Eigen::Isometry3d target = forward_kinematics(m, testing::random_q(m, rng));
  const IkResult a = solve_ik(m, target, m.ready), b = solve_ik(m, target, m.ready);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.seeds_tried, b.seeds_tried);
}

TEST(Ik, SeededFromTheCurrentPoseFirst) {
  const ArmModel m = panda();
  std::mt19937 rng(9);
  const Eigen::VectorXd q_true = testing::random_q(m, rng, 0.2);
  const Eigen::Isometry3d target = forward_kinematics(m, q_true);
  const IkResult r = solve_ik(m, target, q_true);
  EXPECT_TRUE(r.reached);
  EXPECT_EQ(r.seeds_tried, 1);
  EXPECT_LT((r.q - q_true).norm(), 1e-6) << "already there: nothing should move";
}

TEST(Ik, PreferClosestPicksTheNearestReachedSolution) {
  const ArmModel m = panda();
  std::mt19937 rng(10);
  int compared = 0;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Isometry3d target = forward_kinematics(m, testing::random_q(m, rng));
    const Eigen::VectorXd current = testing::random_q(m, rng);
    IkOptions first;
    const IkResult a = solve_ik(m, target, current, first);
    IkOptions closest;
    closest.prefer_closest = true;
    const IkResult b = solve_ik(m, target, current, closest);
    EXPECT_EQ(b.seeds_tried, closest.max_seeds);
    if (!a.reached) continue;
    ASSERT_TRUE(b.reached);
    ++compared;
    // The first-reached seed is one of those prefer_closest tried.
    EXPECT_LE((b.q - current).norm(), (a.q - current).norm() + 1e-9) << "pose " << k;
  }
  EXPECT_GE(compared, 15);
}

TEST(Ik, SolutionsStayWithinLimitsNearALimit) {
  const ArmModel m = panda();
  std::mt19937 rng(11);
  for (int k = 0; k < 30; ++k) {
    // Targets near the boundary of joint 4 (q4 close to its upper limit -0.0698).
    Eigen::VectorXd q = testing::random_q(m, rng);
    q[3] = -0.08;
    const IkResult r = solve_ik(m, forward_kinematics(m, q), m.ready);
    EXPECT_TRUE(m.within_limits(r.q)) << "pose " << k;
  }
}

TEST(Ik, PositionOnlyAndFreeApproachRotation) {
  const ArmModel m = panda();
  std::mt19937 rng(12);
  int reached_position = 0, reached_free = 0;
  for (int k = 0; k < 30; ++k) {
    const Eigen::VectorXd q_true = testing::random_q(m, rng);
    const Eigen::Isometry3d pose = forward_kinematics(m, q_true);
    // Position only: the orientation asked for is arbitrary and ignored.
    Eigen::Isometry3d odd = pose;
    odd.linear() = Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    IkOptions position;
    position.mode = IkMode::position_only;
    const IkResult p = solve_ik(m, odd, m.ready, position);
    if (p.reached) {
      ++reached_position;
      EXPECT_LE((forward_kinematics(m, p.q).translation() - pose.translation()).norm(), 1e-3);
      EXPECT_EQ(p.orientation_error, 0.0);
    }
    // Free rotation about the approach axis: the target turned 1 rad about its own z is accepted as it stands.
    Eigen::Isometry3d turned = pose * Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ());
    IkOptions free;
    free.mode = IkMode::free_approach_rotation;
    const IkResult f = solve_ik(m, turned, m.ready, free);
    if (f.reached) {
      ++reached_free;
      const Eigen::Isometry3d got = forward_kinematics(m, f.q);
      EXPECT_LE((got.translation() - pose.translation()).norm(), 1e-3);
      EXPECT_LE(std::acos(std::min(1.0, got.linear().col(2).dot(pose.linear().col(2)))), 0.5 * kDeg);
    }
  }
  EXPECT_GE(reached_position, 29);
  EXPECT_GE(reached_free, 29);
}

TEST(Ik, ResidualJacobianMatchesCentralDifferences) {
  const ArmModel m = panda();
  std::mt19937 rng(13);
  for (IkMode mode : {IkMode::full_pose, IkMode::free_approach_rotation, IkMode::position_only}) {
    IkOptions options;
    options.mode = mode;
    for (int k = 0; k < 20; ++k) {
      const Eigen::Isometry3d target = forward_kinematics(m, testing::random_q(m, rng));
      const Eigen::VectorXd q = testing::random_q(m, rng);
      Jacobian analytic;
      ik_residual(m, target, q, options, &analytic);
      Jacobian numeric(6, 7);
      const double h = 1e-6;
      for (int i = 0; i < 7; ++i) {
        Eigen::VectorXd qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        numeric.col(i) = (ik_residual(m, target, qp, options, nullptr) - ik_residual(m, target, qm, options, nullptr)) / (2 * h);
      }
      // Skip configurations near a rotation of pi, where the rotation vector's direction flips.
      if (mode == IkMode::full_pose && ik_residual(m, target, q, options, nullptr).tail<3>().norm() > 0.1 * 3.0) continue;
      EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-6) << "mode " << static_cast<int>(mode) << " pose " << k;
    }
  }
}

TEST(Ik, BadInputsAreRejected) {
  const ArmModel m = panda();
  const Eigen::Isometry3d target = forward_kinematics(m, m.ready);
  EXPECT_THROW(solve_ik(m, target, Eigen::VectorXd::Zero(6)), std::invalid_argument);
  IkOptions none;
  none.max_seeds = 0;
  EXPECT_THROW(solve_ik(m, target, m.ready, none), std::invalid_argument);
}

}  // namespace
}  // namespace affctx::arm
