// Eye-to-hand calibration: a camera fixed in the world watches a marker fixed on the hand. From pairs (TCP pose in
// the base from the arm's FK, marker pose in the camera from the camera) it solves both unknowns at once:
//   base_from_tcp_i * tcp_from_marker = base_from_camera * camera_from_marker_i      (A_i Y = X B_i)
// by a closed-form start (Park-Martin rotation + least-squares translation on relative motions), then Ceres on
// quaternion + translation parameters (EigenQuaternionManifold): plain least squares, then a robust loss.
// Requires >= 3 pairs whose arm rotations are not all about one axis; guarantees per-pair residual statistics.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace affctx::arm {

struct CalibrationPair {
  Eigen::Isometry3d base_from_tcp = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d camera_from_marker = Eigen::Isometry3d::Identity();
};

enum class RobustLoss { none, huber, cauchy };
enum class CalibrationStart {
  closed_form,  // from closed_form_eye_to_hand(): needs no guess
  identity,     // from Y = I and X = I or X turned half a turn about a base axis (four starts, the best kept)
};

struct CalibrationOptions {
  RobustLoss loss = RobustLoss::huber;
  // Each pair's residual is [translation / translation_sigma; rotation / rotation_sigma]: the expected noise, so
  // one millimetre and 0.1 degree weigh alike and loss_scale is in units of that noise.
  double translation_sigma = 0.001;                         // m
  double rotation_sigma = 0.1 * 3.14159265358979 / 180.0;  // rad
  double loss_scale = 3.0;  // a pair whose whitened residual norm exceeds this is down-weighted by the robust loss
  CalibrationStart start = CalibrationStart::closed_form;
  // A pair counts as an outlier when either error exceeds these (reported, never removed).
  double outlier_translation = 0.005;                      // m
  double outlier_rotation = 1.0 * 3.14159265358979 / 180.0;  // rad
  int max_iterations = 200;
};

struct ResidualStatistics {
  double mean = 0.0, median = 0.0, max = 0.0;
};

struct CalibrationResult {
  Eigen::Isometry3d base_from_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d tcp_from_marker = Eigen::Isometry3d::Identity();
  // Per pair, the disagreement between the marker pose through the arm (A_i Y) and through the camera (X B_i).
  std::vector<double> translation_errors_mm;
  std::vector<double> rotation_errors_deg;
  ResidualStatistics translation_mm, rotation_deg;
  std::vector<int> outliers;  // indices of pairs beyond the outlier thresholds
  int iterations = 0;         // Ceres iterations, both stages
  bool converged = false;     // Ceres reported convergence in the robust stage
  std::string solver_report;  // Ceres's brief report of the robust stage
};

CalibrationResult calibrate_eye_to_hand(const std::vector<CalibrationPair>& pairs,
                                        const CalibrationOptions& options = {});

// The closed-form start alone (also useful as a check): solves C Y = Y D over relative motions
// C = A_j^-1 A_i, D = B_j^-1 B_i, then X as the chordal mean of A_i Y B_i^-1. Throws std::invalid_argument when the
// motions do not determine the rotation (fewer than two distinct rotation axes).
void closed_form_eye_to_hand(const std::vector<CalibrationPair>& pairs, Eigen::Isometry3d* base_from_camera,
                             Eigen::Isometry3d* tcp_from_marker);

// Fills the residual fields (errors, statistics, outliers) of `result` for its X and Y.
void measure_calibration_residuals(const std::vector<CalibrationPair>& pairs, const CalibrationOptions& options,
                                   CalibrationResult* result);

}  // namespace affctx::arm
