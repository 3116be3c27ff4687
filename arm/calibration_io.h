// JSON files of eye-to-hand calibration (`affctx calibrate`): reading the observed pairs, writing the result.
// Pairs file, matrices 4x4 row-major as four rows of four or sixteen numbers, metres:
//   {"arm": "panda.yaml" | {<the keys of a YAML arm: section>},       (optional; default the Panda; a path is
//                                                                      relative to the pairs file)
//    "pairs": [{"joints": [q1, ..., qn]} or {"base_from_tcp": M},     (joints: the TCP pose comes from FK)
//              + "camera_from_marker": M, ...]}                       (at least 3 pairs)
// Requires nothing of the file: every defect (missing key, wrong shape, non-finite number, a matrix that is not
// a rigid transform, fewer than 3 pairs) throws std::invalid_argument naming the file and the key.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "arm/arm_model.h"
#include "arm/calibration.h"

namespace affctx::arm {

struct CalibrationInput {
  ArmModel arm;  // the model the joint angles were turned into TCP poses with
  std::vector<CalibrationPair> pairs;
};

// `arm_override`, when given, replaces the file's "arm" entry.
CalibrationInput read_calibration_pairs(const std::filesystem::path& file,
                                        const std::optional<ArmModel>& arm_override = std::nullopt);

// A 4x4 row-major rigid transform from JSON (four rows of four, or sixteen numbers). The rotation must be
// orthonormal to 1e-4 and right-handed, the last row (0 0 0 1) to 1e-6; the rotation is then re-orthonormalised so
// printing rounding does not leak into the solve. `where` names the value in errors.
Eigen::Isometry3d rigid_transform_from_json(const nlohmann::json& value, const std::string& where);
// The other way round: sim::pose_to_json (sim/scene_json.h), four rows of four.

// The result with its options and statistics: {"base_from_camera", "tcp_from_marker" (4x4 row-major, plus
// translation and quaternion xyzw), "statistics": {translation_mm, rotation_deg: {mean, median, max}, outliers},
// "pairs": [{translation_mm, rotation_deg, outlier}], "solver": {...}}.
nlohmann::json calibration_result_to_json(const CalibrationResult& result, const CalibrationOptions& options);
// Writes calibration_result_to_json atomically.
void write_calibration_result(const std::filesystem::path& file, const CalibrationResult& result,
                              const CalibrationOptions& options);

}  // namespace affctx::arm
