// `affctx calibrate --pairs F.json [--out result.json] [--arm arm.yaml] [--loss huber|cauchy|none] ...`: eye-to-hand
// calibration of a fixed camera against the arm from observed marker poses (robot/calibration.h); prints both
// transforms and the per-pair residual statistics, and writes them as JSON with --out.
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

#include "apps/command.h"
#include "robot/calibration.h"
#include "robot/calibration_io.h"

namespace affctx::apps {
namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

struct CalibrateOptions {
  std::string pairs;
  std::string out;
  std::string arm;
  std::string loss = "huber";
  std::string start = "closed-form";
  double loss_scale = 3.0;
  double translation_sigma_mm = 1.0;
  double rotation_sigma_deg = 0.1;
  double outlier_mm = 5.0;
  double outlier_deg = 1.0;
};

void print_pose(const char* name, const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  std::cout << name << " (4x4 row-major, metres):\n";
  for (int r = 0; r < 4; ++r) {
    std::cout << "  ";
    for (int c = 0; c < 4; ++c) std::cout << std::fixed << std::setprecision(6) << std::setw(11) << t.matrix()(r, c) << " ";
    std::cout << "\n";
  }
  std::cout << "  translation " << t.translation().transpose() << ", quaternion xyzw " << q.x() << " " << q.y() << " "
            << q.z() << " " << q.w() << "\n";
}

const char* kPairsHelp =
    "JSON file of observed pairs: {\"arm\": optional (a YAML file with an arm: section, relative to this file, or "
    "the same keys inline; default the Panda), \"pairs\": [{\"joints\": [n angles, rad]} or {\"base_from_tcp\": "
    "4x4}, each with \"camera_from_marker\": 4x4}, ...]}; 4x4 = four rows of four numbers (row-major) or sixteen "
    "numbers, metres; at least 3 pairs";

Registration calibrate_command("calibrate", "eye-to-hand calibration: camera-in-base and marker-on-hand from observed pairs",
                 [](CLI::App& sub) {
  auto opt = std::make_shared<CalibrateOptions>();
  sub.add_option("--pairs", opt->pairs, kPairsHelp)->required()->check(CLI::ExistingFile);
  sub.add_option("--out", opt->out, "write the result and statistics here as JSON (atomically)");
  sub.add_option("--arm", opt->arm, "YAML file with the arm: section, replacing the pairs file's \"arm\"")
      ->check(CLI::ExistingFile);
  sub.add_option("--loss", opt->loss, "robust loss of the second stage")->check(CLI::IsMember({"huber", "cauchy", "none"}));
  sub.add_option("--loss-scale", opt->loss_scale, "where the robust loss starts, in noise sigmas (default 3)");
  sub.add_option("--start", opt->start, "initial guess")->check(CLI::IsMember({"closed-form", "identity"}));
  sub.add_option("--translation-sigma-mm", opt->translation_sigma_mm, "expected translation noise (default 1 mm)");
  sub.add_option("--rotation-sigma-deg", opt->rotation_sigma_deg, "expected rotation noise (default 0.1 degree)");
  sub.add_option("--outlier-mm", opt->outlier_mm, "a pair beyond this translation error is an outlier (default 5)");
  sub.add_option("--outlier-deg", opt->outlier_deg, "a pair beyond this rotation error is an outlier (default 1)");
  sub.callback([opt] {
    std::optional<arm::ArmModel> arm_override;
    if (!opt->arm.empty()) arm_override = arm::load_arm_model(opt->arm);
    const arm::CalibrationInput input = arm::read_calibration_pairs(opt->pairs, arm_override);

    arm::CalibrationOptions options;
    options.loss = opt->loss == "huber" ? arm::RobustLoss::huber
                   : opt->loss == "cauchy" ? arm::RobustLoss::cauchy : arm::RobustLoss::none;
    options.loss_scale = opt->loss_scale;
    options.start = opt->start == "identity" ? arm::CalibrationStart::identity : arm::CalibrationStart::closed_form;
    options.translation_sigma = opt->translation_sigma_mm * 1e-3;
    options.rotation_sigma = opt->rotation_sigma_deg / kDeg;
    options.outlier_translation = opt->outlier_mm * 1e-3;
    options.outlier_rotation = opt->outlier_deg / kDeg;
    const arm::CalibrationResult r = arm::calibrate_eye_to_hand(input.pairs, options);

    std::cout << "eye-to-hand calibration of " << input.pairs.size() << " pairs (arm " << input.arm.name << ", loss "
              << opt->loss << ", start " << opt->start << ")\n";
    print_pose("base_from_camera", r.base_from_camera);
    print_pose("tcp_from_marker", r.tcp_from_marker);
    std::cout << std::fixed << std::setprecision(3) << "per-pair translation error (mm): mean " << r.translation_mm.mean
              << ", median " << r.translation_mm.median << ", max " << r.translation_mm.max << "\n"
              << "per-pair rotation error (deg):    mean " << r.rotation_deg.mean << ", median "
              << r.rotation_deg.median << ", max " << r.rotation_deg.max << "\n"
              << "outliers (> " << opt->outlier_mm << " mm or > " << opt->outlier_deg << " deg): " << r.outliers.size();
    for (int i : r.outliers) std::cout << (i == r.outliers.front() ? " (pairs " : ", ") << i;
    std::cout << (r.outliers.empty() ? "" : ")") << "\n"
              << "solver: " << r.iterations << " iterations, " << (r.converged ? "converged" : "NOT converged") << " ("
              << r.solver_report << ")\n";
    if (!opt->out.empty()) {
      arm::write_calibration_result(opt->out, r, options);
      std::cout << "wrote " << opt->out << "\n";
    }
  });
});

}  // namespace
}  // namespace affctx::apps
