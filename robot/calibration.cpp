#include "robot/calibration.h"

#include "core/rotation.h"
#include "core/statistics.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>

namespace affctx::arm {
namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

// One pair's whitened residual: the marker pose through the arm (A Y) against through the camera (X B).
struct PairResidual {
  PairResidual(const CalibrationPair& pair, double translation_sigma, double rotation_sigma)
      : a_rotation(pair.base_from_tcp.linear()),
        a_translation(pair.base_from_tcp.translation()),
        b_rotation(pair.camera_from_marker.linear()),
        b_translation(pair.camera_from_marker.translation()),
        inv_translation_sigma(1.0 / translation_sigma),
        inv_rotation_sigma(1.0 / rotation_sigma) {}

  // Quaternions in Eigen's memory order (x, y, z, w), as EigenQuaternionManifold expects.
  template <typename T>
  bool operator()(const T* camera_q, const T* camera_t, const T* marker_q, const T* marker_t, T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    using Mat3 = Eigen::Matrix<T, 3, 3>;
    const Eigen::Map<const Eigen::Quaternion<T>> x_q(camera_q), y_q(marker_q);
    const Eigen::Map<const Vec3> x_t(camera_t), y_t(marker_t);
    const Mat3 x_r = x_q.toRotationMatrix(), y_r = y_q.toRotationMatrix();
    const Mat3 arm_r = a_rotation.cast<T>() * y_r;
    const Vec3 arm_t = a_rotation.cast<T>() * y_t + a_translation.cast<T>();
    const Mat3 camera_r = x_r * b_rotation.cast<T>();
    const Vec3 camera_t_b = x_r * b_translation.cast<T>() + x_t;
    for (int k = 0; k < 3; ++k) residual[k] = (arm_t[k] - camera_t_b[k]) * T(inv_translation_sigma);
    // Rotation vector of camera_r^T arm_r (ceres wants column-major matrices).
    const Mat3 delta = camera_r.transpose() * arm_r;
    T angle_axis[3];
    ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(delta.data()), angle_axis);
    for (int k = 0; k < 3; ++k) residual[3 + k] = angle_axis[k] * T(inv_rotation_sigma);
    return true;
  }

  Eigen::Matrix3d a_rotation;
  Eigen::Vector3d a_translation;
  Eigen::Matrix3d b_rotation;
  Eigen::Vector3d b_translation;
  double inv_translation_sigma, inv_rotation_sigma;
};

ResidualStatistics statistics(std::vector<double> values) {
  ResidualStatistics s;
  if (values.empty()) return s;
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  s.max = *std::max_element(values.begin(), values.end());
  s.median = median(values);
  return s;
}

void check_pairs(const std::vector<CalibrationPair>& pairs) {
  if (pairs.size() < 3)
    throw std::invalid_argument("eye-to-hand calibration needs at least 3 pairs, got " + std::to_string(pairs.size()));
  for (size_t i = 0; i < pairs.size(); ++i) {
    if (!pairs[i].base_from_tcp.matrix().allFinite() || !pairs[i].camera_from_marker.matrix().allFinite())
      throw std::invalid_argument("eye-to-hand calibration: pair " + std::to_string(i) + " is not finite");
  }
}

}  // namespace

void closed_form_eye_to_hand(const std::vector<CalibrationPair>& pairs, Eigen::Isometry3d* base_from_camera,
                             Eigen::Isometry3d* tcp_from_marker) {
  check_pairs(pairs);
  const int n = static_cast<int>(pairs.size());
  // Relative motions between pairs: all of them for small sets, a band of neighbours for large ones (the count
  // grows as n^2 and a band of 20 already spans the set's rotation axes).
  std::vector<std::pair<int, int>> motions;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n && (n <= 100 || j <= i + 20); ++j) motions.emplace_back(i, j);

  // Rotation: log(R_C) = R_Y log(R_D) for every motion; Kabsch on the rotation vectors (long ones weigh more,
  // which is right: a small rotation's axis is mostly noise).
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  std::vector<Eigen::Isometry3d> c(motions.size()), d(motions.size());
  for (size_t k = 0; k < motions.size(); ++k) {
    const auto [i, j] = motions[k];
    c[k] = pairs[j].base_from_tcp.inverse() * pairs[i].base_from_tcp;
    d[k] = pairs[j].camera_from_marker.inverse() * pairs[i].camera_from_marker;
    h += log_rotation(c[k].linear()) * log_rotation(d[k].linear()).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv[1] > 1e-6 * std::max(sv[0], 1e-12)))
    throw std::invalid_argument(
        "eye-to-hand calibration: the arm's motions turn about fewer than two distinct axes; the hand rotation "
        "is not determined (move the wrist about different axes between pairs)");
  const Eigen::Matrix3d y_r = nearest_rotation(h);

  // Translation: (R_C - I) t_Y = R_Y t_D - t_C, stacked over all motions.
  Eigen::MatrixXd lhs(3 * motions.size(), 3);
  Eigen::VectorXd rhs(3 * motions.size());
  for (size_t k = 0; k < motions.size(); ++k) {
    lhs.block<3, 3>(3 * k, 0) = c[k].linear() - Eigen::Matrix3d::Identity();
    rhs.segment<3>(3 * k) = y_r * d[k].translation() - c[k].translation();
  }
  const Eigen::Vector3d y_t = lhs.colPivHouseholderQr().solve(rhs);
  Eigen::Isometry3d y = Eigen::Isometry3d::Identity();
  y.linear() = y_r;
  y.translation() = y_t;

  // X = A_i Y B_i^-1 for every pair; average.
  Eigen::Matrix3d rotation_sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d translation_sum = Eigen::Vector3d::Zero();
  for (const auto& p : pairs) {
    const Eigen::Isometry3d x = p.base_from_tcp * y * p.camera_from_marker.inverse();
    rotation_sum += x.linear();
    translation_sum += x.translation();
  }
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.linear() = nearest_rotation(rotation_sum);
  x.translation() = translation_sum / static_cast<double>(n);
  *base_from_camera = x;
  *tcp_from_marker = y;
}

void measure_calibration_residuals(const std::vector<CalibrationPair>& pairs, const CalibrationOptions& options,
                                   CalibrationResult* result) {
  result->translation_errors_mm.clear();
  result->rotation_errors_deg.clear();
  result->outliers.clear();
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Eigen::Isometry3d through_arm = pairs[i].base_from_tcp * result->tcp_from_marker;
    const Eigen::Isometry3d through_camera = result->base_from_camera * pairs[i].camera_from_marker;
    const double t = (through_arm.translation() - through_camera.translation()).norm();
    const double r = Eigen::AngleAxisd(through_camera.linear().transpose() * through_arm.linear()).angle();
    result->translation_errors_mm.push_back(t * 1e3);
    result->rotation_errors_deg.push_back(r * kDeg);
    if (t > options.outlier_translation || r > options.outlier_rotation) result->outliers.push_back(static_cast<int>(i));
  }
  result->translation_mm = statistics(result->translation_errors_mm);
  result->rotation_deg = statistics(result->rotation_errors_deg);
}

CalibrationResult calibrate_eye_to_hand(const std::vector<CalibrationPair>& pairs, const CalibrationOptions& options) {
  check_pairs(pairs);
  if (!(options.translation_sigma > 0.0) || !(options.rotation_sigma > 0.0) || !(options.loss_scale > 0.0))
    throw std::invalid_argument("eye-to-hand calibration: sigmas and loss_scale must be > 0");

  // Starts: the closed form, or the identity together with the camera turned half a turn about each base axis.
  // From the identity alone a camera looking down (about 180 degrees from the base frame) can stall in a local
  // minimum with both rotations half a turn off; one of the four starts lies in the right basin.
  std::vector<Eigen::Isometry3d> camera_starts;
  Eigen::Isometry3d marker_start = Eigen::Isometry3d::Identity();
  if (options.start == CalibrationStart::closed_form) {
    Eigen::Isometry3d x;
    closed_form_eye_to_hand(pairs, &x, &marker_start);
    camera_starts.push_back(x);
  } else {
    camera_starts.push_back(Eigen::Isometry3d::Identity());
    for (const Eigen::Vector3d axis : {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()})
      camera_starts.push_back(Eigen::Isometry3d(Eigen::AngleAxisd(3.14159265358979323846, axis)));
  }

  // Parameters: quaternion (x, y, z, w) and translation of each unknown.
  struct Unknowns {
    Eigen::Quaterniond x_q, y_q;
    Eigen::Vector3d x_t, y_t;
  };
  CalibrationResult result;
  // The solve's summary, of the start kept and of the robust stage, is the one the result reports.
  auto solve = [&](Unknowns& u, RobustLoss stage_loss, ceres::Solver::Summary* summary_out) {
    ceres::Problem problem;
    for (const auto& pair : pairs) {
      ceres::LossFunction* loss = nullptr;
      // Ceres's loss scale a acts on the squared norm s: Huber is quadratic for s < a^2.
      if (stage_loss == RobustLoss::huber) loss = new ceres::HuberLoss(options.loss_scale);
      if (stage_loss == RobustLoss::cauchy) loss = new ceres::CauchyLoss(options.loss_scale);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PairResidual, 6, 4, 3, 4, 3>(new PairResidual(
                                   pair, options.translation_sigma, options.rotation_sigma)),
                               loss, u.x_q.coeffs().data(), u.x_t.data(), u.y_q.coeffs().data(), u.y_t.data());
    }
    problem.SetManifold(u.x_q.coeffs().data(), new ceres::EigenQuaternionManifold);
    problem.SetManifold(u.y_q.coeffs().data(), new ceres::EigenQuaternionManifold);
    ceres::Solver::Options solver_options;
    solver_options.linear_solver_type = ceres::DENSE_QR;
    solver_options.max_num_iterations = options.max_iterations;
    solver_options.num_threads = 1;
    solver_options.logging_type = ceres::SILENT;
    solver_options.function_tolerance = 1e-12;
    solver_options.parameter_tolerance = 1e-12;
    ceres::Solve(solver_options, &problem, summary_out);
    result.iterations += static_cast<int>(summary_out->iterations.size()) - 1;
    return summary_out->final_cost;
  };

  // Stage 1, plain least squares, pulls a far start into the basin; stage 2 then discounts the pairs that
  // disagree. A robust loss from a far start would discount every pair and stall.
  Unknowns best;
  ceres::Solver::Summary best_summary;
  double best_cost = std::numeric_limits<double>::infinity();
  for (const Eigen::Isometry3d& x : camera_starts) {
    Unknowns u{Eigen::Quaterniond(x.linear()), Eigen::Quaterniond(marker_start.linear()), x.translation(),
               marker_start.translation()};
    ceres::Solver::Summary summary;
    const double cost = solve(u, RobustLoss::none, &summary);
    if (cost < best_cost) {
      best_cost = cost;
      best = u;
      best_summary = summary;
    }
  }
  if (options.loss != RobustLoss::none) solve(best, options.loss, &best_summary);
  result.converged = best_summary.termination_type == ceres::CONVERGENCE;
  result.solver_report = best_summary.BriefReport();
  const Eigen::Quaterniond x_q = best.x_q, y_q = best.y_q;
  const Eigen::Vector3d x_t = best.x_t, y_t = best.y_t;

  result.base_from_camera.setIdentity();
  result.base_from_camera.linear() = x_q.normalized().toRotationMatrix();
  result.base_from_camera.translation() = x_t;
  result.tcp_from_marker.setIdentity();
  result.tcp_from_marker.linear() = y_q.normalized().toRotationMatrix();
  result.tcp_from_marker.translation() = y_t;
  measure_calibration_residuals(pairs, options, &result);
  return result;
}

}  // namespace affctx::arm
