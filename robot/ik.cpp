#include "robot/ik.h"

#include "core/rotation.h"

#include <ceres/ceres.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace affctx::arm {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// Rotation vector of a rotation matrix (axis * angle, angle in [0, pi]).
// Inverse of SO(3)'s right Jacobian at phi: log(R exp([d]x)) = log(R) + Jr^-1(log R) d + O(d^2).
Eigen::Matrix3d inverse_right_jacobian(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d k = skew(phi);
  // The coefficient's series below 1e-4 rad: the closed form loses all digits to cancellation there.
  const double c = theta < 1e-4 ? 1.0 / 12.0 + theta * theta / 720.0
                                : 1.0 / (theta * theta) - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  return Eigen::Matrix3d::Identity() + 0.5 * k + c * k * k;
}

// The IK residual as a Ceres cost: one parameter block, the n joint angles; six residuals.
class PoseCost final : public ceres::CostFunction {
 public:
  PoseCost(const ArmModel& model, const Eigen::Isometry3d& target, const IkOptions& options)
      : model_(model), target_(target), options_(options) {
    set_num_residuals(6);
    mutable_parameter_block_sizes()->push_back(model.dof());
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Eigen::VectorXd> q(parameters[0], model_.dof());
    const bool want_jacobian = jacobians && jacobians[0];
    Eigen::Map<Eigen::Matrix<double, 6, 1>> r(residuals);
    r = ik_residual(model_, target_, q, options_, want_jacobian ? &jacobian_ : nullptr);
    if (want_jacobian) {
      // Ceres wants row-major residuals x parameters.
      Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>>(jacobians[0], 6, model_.dof()) =
          jacobian_;
    }
    return true;
  }

 private:
  const ArmModel& model_;
  Eigen::Isometry3d target_;
  IkOptions options_;
  mutable Jacobian jacobian_;  // scratch, kept to avoid an allocation per evaluation
};

// Stops a seed's solve as soon as the residual is far inside tolerance: |r| <= eps bounds both the position error
// (<= eps) and the orientation error (<= eps / w), so continuing would only polish a solution already accepted.
class GoodEnough final : public ceres::IterationCallback {
 public:
  explicit GoodEnough(double residual_norm) : cost_(0.5 * residual_norm * residual_norm) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    return summary.cost <= cost_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  double cost_;
};

}  // namespace

Eigen::Matrix<double, 6, 1> ik_residual(const ArmModel& model, const Eigen::Isometry3d& target,
                                        const Eigen::VectorXd& q, const IkOptions& options, Jacobian* jacobian) {
  const Eigen::Isometry3d pose = tcp_pose_and_jacobian(model, q, jacobian);
  const double w = options.orientation_weight;
  Eigen::Matrix<double, 6, 1> r;
  r.head<3>() = pose.translation() - target.translation();
  switch (options.mode) {
    case IkMode::full_pose: {
      const Eigen::Matrix3d error = target.linear().transpose() * pose.linear();
      const Eigen::Vector3d phi = log_rotation(error);
      r.tail<3>() = w * phi;
      // R(q + dq) = exp([J_w dq]x) R(q), so R_t^T R(q + dq) = E exp([R^T J_w dq]x).
      if (jacobian)
        jacobian->bottomRows<3>() = w * inverse_right_jacobian(phi) * pose.linear().transpose() * jacobian->bottomRows<3>();
      break;
    }
    case IkMode::position_only:
      r.tail<3>().setZero();
      if (jacobian) jacobian->bottomRows<3>().setZero();
      break;
    case IkMode::free_approach_rotation: {
      const Eigen::Vector3d z = pose.linear().col(2);
      r.tail<3>() = w * (z - target.linear().col(2));
      // dz = w x z = -[z]x J_w dq.
      if (jacobian) jacobian->bottomRows<3>() = -w * skew(z) * jacobian->bottomRows<3>();
      break;
    }
  }
  return r;
}

void ik_errors(const ArmModel& model, const Eigen::Isometry3d& target, const Eigen::VectorXd& q, IkMode mode,
               double* position_error, double* orientation_error) {
  const Eigen::Isometry3d pose = forward_kinematics(model, q);
  *position_error = (pose.translation() - target.translation()).norm();
  switch (mode) {
    case IkMode::full_pose:
      *orientation_error = Eigen::AngleAxisd(target.linear().transpose() * pose.linear()).angle();
      break;
    case IkMode::position_only: *orientation_error = 0.0; break;
    case IkMode::free_approach_rotation: {
      const double c = pose.linear().col(2).dot(target.linear().col(2));
      *orientation_error = std::acos(std::min(1.0, std::max(-1.0, c)));
      break;
    }
  }
}

std::string IkResult::describe() const {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  return std::string(reached ? "reached" : "not reached") + ": position error " + format_fixed(position_error * 1e3, 3) +
         " mm, orientation error " + format_fixed(orientation_error * kDeg, 3) + " deg, residual " +
         format_fixed(residual * 1e3, 3) + " mm, " + std::to_string(seeds_tried) + " seed(s), " +
         std::to_string(iterations) + " iteration(s)";
}

IkResult solve_ik(const ArmModel& model, const Eigen::Isometry3d& target, const Eigen::VectorXd& q_current,
                  const IkOptions& options) {
  const int n = model.dof();
  if (q_current.size() != n)
    throw std::invalid_argument("solve_ik: current q has " + std::to_string(q_current.size()) + " entries for a " +
                                std::to_string(n) + "-joint arm");
  if (!q_current.allFinite()) throw std::invalid_argument("solve_ik: current q is not finite");
  if (!target.matrix().allFinite()) throw std::invalid_argument("solve_ik: target pose is not finite");
  if (options.max_seeds < 1) throw std::invalid_argument("solve_ik: max_seeds must be >= 1");
  if (!(options.position_tolerance > 0.0) || !(options.orientation_tolerance > 0.0) ||
      !(options.orientation_weight > 0.0))
    throw std::invalid_argument("solve_ik: tolerances and orientation_weight must be > 0");

  PoseCost cost(model, target, options);
  // The problem holds this buffer's address: it is written in place, never reassigned (an Eigen move-assignment
  // would swap the storage and leave Ceres with freed memory).
  std::vector<double> buffer(n);
  Eigen::Map<Eigen::VectorXd> q(buffer.data(), n);
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  problem.AddResidualBlock(&cost, nullptr, buffer.data());
  if (options.respect_limits) {
    for (int i = 0; i < n; ++i) {
      problem.SetParameterLowerBound(buffer.data(), i, model.joints[i].lower);
      problem.SetParameterUpperBound(buffer.data(), i, model.joints[i].upper);
    }
  }

  GoodEnough good_enough(0.01 * std::min(options.position_tolerance,
                                         options.orientation_weight * options.orientation_tolerance));
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations_per_seed;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.function_tolerance = 1e-10;
  solver_options.gradient_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-10;
  solver_options.callbacks.push_back(&good_enough);
  solver_options.update_state_every_iteration = false;

  std::mt19937 rng(options.random_seed);
  auto seed = [&](int k) -> Eigen::VectorXd {
    if (k == 0) return options.respect_limits ? model.clamp_to_limits(q_current) : q_current;
    if (k == 1) return model.ready;
    Eigen::VectorXd s(n);
    for (int i = 0; i < n; ++i)
      s[i] = std::uniform_real_distribution<double>(model.joints[i].lower, model.joints[i].upper)(rng);
    return s;
  };

  IkResult best;
  best.residual = std::numeric_limits<double>::infinity();
  IkResult closest;  // the reached solution nearest q_current, for prefer_closest
  double closest_distance = std::numeric_limits<double>::infinity();
  int seeds_tried = 0, iterations = 0;
  for (int k = 0; k < options.max_seeds; ++k) {
    q = seed(k);
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    ++seeds_tried;
    iterations += static_cast<int>(summary.iterations.size()) - 1;  // the first entry is the starting point

    IkResult r;
    r.q = q;
    r.residual = ik_residual(model, target, q, options, nullptr).norm();
    ik_errors(model, target, q, options.mode, &r.position_error, &r.orientation_error);
    r.reached = r.position_error <= options.position_tolerance && r.orientation_error <= options.orientation_tolerance &&
                (!options.respect_limits || model.within_limits(q));
    if (!best.reached && (r.reached || r.residual < best.residual)) best = r;
    if (r.reached) {
      if (!options.prefer_closest) break;
      const double distance = (q - q_current).norm();
      if (distance < closest_distance) {
        closest_distance = distance;
        closest = r;
      }
    }
  }
  IkResult result = options.prefer_closest && closest.reached ? closest : best;
  result.seeds_tried = seeds_tried;
  result.iterations = iterations;
  return result;
}

}  // namespace affctx::arm
