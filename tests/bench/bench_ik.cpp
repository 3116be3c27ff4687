// Speed of robot/ik.h on the Panda: full IK solves of random reachable poses (FK of uniform in-limit joint angles),
// seeded from the ready pose as a caller without a guess would, with the median, 90th percentile and success
// rate over the pose set as counters; and one evaluation of the residual with its Jacobian, analytic (what the
// solver uses) against Ceres autodiff of the same residual, to justify the analytic one.
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include "robot/ik.h"
#include "robot/kinematics.h"

namespace affctx::arm {
namespace {

std::vector<Eigen::Isometry3d> reachable_poses(const ArmModel& m, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < count; ++k) {
    Eigen::VectorXd q(m.dof());
    for (int i = 0; i < m.dof(); ++i)
      q[i] = std::uniform_real_distribution<double>(m.joints[i].lower, m.joints[i].upper)(rng);
    poses.push_back(forward_kinematics(m, q));
  }
  return poses;
}

// Each iteration solves the next pose of a fixed set of 500; every solve is timed on its own so the counters give
// the median and tail over poses, which the mean per iteration hides (a few poses need many seeds).
void BM_IkSolveFromReady(benchmark::State& state) {
  const ArmModel m = panda();
  const auto poses = reachable_poses(m, 500, 2024);
  std::vector<double> times_ms;
  size_t next = 0;
  int reached = 0, solved = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const IkResult r = solve_ik(m, poses[next], m.ready);
    times_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(r.q.data());
    reached += r.reached;
    ++solved;
    next = (next + 1) % poses.size();
  }
  std::sort(times_ms.begin(), times_ms.end());
  state.counters["median_ms"] = times_ms[times_ms.size() / 2];
  state.counters["p90_ms"] = times_ms[times_ms.size() * 9 / 10];
  state.counters["max_ms"] = times_ms.back();
  state.counters["reached_pct"] = 100.0 * reached / solved;
}
BENCHMARK(BM_IkSolveFromReady)->Iterations(500)->Unit(benchmark::kMillisecond);

// The full-pose residual templated for Ceres's autodiff: the same DH chain and log(R_t^T R) as ik_residual.
struct AutodiffPoseResidual {
  const ArmModel* model;
  Eigen::Isometry3d target;
  double weight;
  template <typename T>
  bool operator()(T const* const* parameters, T* residual) const {
    using Mat4 = Eigen::Matrix<T, 4, 4>;
    Mat4 t = Mat4::Identity();
    auto link = [](double a, double d, double alpha, const T& theta) {
      const T ct = cos(theta), st = sin(theta);
      const double ca = std::cos(alpha), sa = std::sin(alpha);
      Mat4 m;
      m << ct, -st, T(0), T(a), st * ca, ct * ca, T(-sa), T(-sa * d), st * sa, ct * sa, T(ca), T(ca * d), T(0), T(0),
          T(0), T(1);
      return m;
    };
    for (int i = 0; i < model->dof(); ++i) {
      const JointSpec& j = model->joints[i];
      t = t * link(j.a, j.d, j.alpha, parameters[0][i] + T(j.theta_offset));
    }
    t = t * link(model->flange.a, model->flange.d, model->flange.alpha, T(0)) * model->flange_from_tcp.matrix().cast<T>();
    for (int k = 0; k < 3; ++k) residual[k] = t(k, 3) - T(target.translation()[k]);
    const Eigen::Matrix<T, 3, 3> error = target.linear().transpose().cast<T>() * t.template topLeftCorner<3, 3>();
    T aa[3];
    ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(error.data()), aa);
    for (int k = 0; k < 3; ++k) residual[3 + k] = T(weight) * aa[k];
    return true;
  }
};

void BM_ResidualJacobianAnalytic(benchmark::State& state) {
  const ArmModel m = panda();
  const auto poses = reachable_poses(m, 1, 7);
  Eigen::VectorXd q = m.ready;
  Jacobian j;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ik_residual(m, poses[0], q, IkOptions{}, &j));
    benchmark::DoNotOptimize(j.data());
  }
}
BENCHMARK(BM_ResidualJacobianAnalytic)->Unit(benchmark::kMicrosecond);

void BM_ResidualJacobianAutodiff(benchmark::State& state) {
  const ArmModel m = panda();
  const auto poses = reachable_poses(m, 1, 7);
  ceres::DynamicAutoDiffCostFunction<AutodiffPoseResidual, 8> cost(
      new AutodiffPoseResidual{&m, poses[0], IkOptions{}.orientation_weight});
  cost.AddParameterBlock(m.dof());
  cost.SetNumResiduals(6);
  std::vector<double> q(m.ready.data(), m.ready.data() + 7), residual(6), jacobian(6 * 7);
  const double* parameters[] = {q.data()};
  double* jacobians[] = {jacobian.data()};
  for (auto _ : state) {
    cost.Evaluate(parameters, residual.data(), jacobians);
    benchmark::DoNotOptimize(jacobian.data());
  }
  // The two agree, or the comparison means nothing.
  Jacobian analytic;
  const Eigen::Matrix<double, 6, 1> r =
      ik_residual(m, poses[0], Eigen::Map<const Eigen::VectorXd>(q.data(), 7), IkOptions{}, &analytic);
  const Eigen::Map<const Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> autodiff(jacobian.data());
  state.counters["max_jacobian_difference"] = (analytic - autodiff).cwiseAbs().maxCoeff();
  state.counters["max_residual_difference"] =
      (r - Eigen::Map<const Eigen::Matrix<double, 6, 1>>(residual.data())).cwiseAbs().maxCoeff();
}
BENCHMARK(BM_ResidualJacobianAutodiff)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace affctx::arm

BENCHMARK_MAIN();
