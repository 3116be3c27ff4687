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

#include "robot/arm_model.h"
#include "robot/calibration.h"

namespace affctx::arm {

struct CalibrationInput {
  ArmModel arm;  // the model the joint angles were turned into TCP poses with
  std::vector<CalibrationPair> pairs;
};

// `arm_override`, when given, replaces the file's "arm" entry.
CalibrationInput read_calibration_pairs(const std::filesystem::path& file,
                                        const std::optional<ArmModel>& arm_override = std::nullopt);

// A pose in a pairs file is read by pose_from_json (core/pose.h): 4x4 row-major or sixteen numbers, checked rigid.

// The result with its options and statistics: {"base_from_camera", "tcp_from_marker" (4x4 row-major, plus
// translation and quaternion xyzw), "statistics": {translation_mm, rotation_deg: {mean, median, max}, outliers},
// "pairs": [{translation_mm, rotation_deg, outlier}], "solver": {...}}.
nlohmann::json calibration_result_to_json(const CalibrationResult& result, const CalibrationOptions& options);
// Writes calibration_result_to_json atomically.
void write_calibration_result(const std::filesystem::path& file, const CalibrationResult& result,
                              const CalibrationOptions& options);

}  // namespace affctx::arm
