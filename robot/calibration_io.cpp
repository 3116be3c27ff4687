#include "robot/calibration_io.h"

#include "core/rotation.h"
#include "core/pose.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/SVD>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "robot/kinematics.h"
#include "core/atomic_file.h"
#include "core/json_file.h"

namespace affctx::arm {
namespace {

[[noreturn]] void fail(const std::string& where, const std::string& message) {
  throw std::invalid_argument(where + ": " + message);
}

// An inline "arm" object becomes the YAML node parse_arm_model reads, so both spellings share one reader.
YAML::Node yaml_from_json(const nlohmann::json& value) {
  YAML::Node node;
  if (value.is_object()) {
    node = YAML::Node(YAML::NodeType::Map);
    for (const auto& [key, item] : value.items()) node[key] = yaml_from_json(item);
  } else if (value.is_array()) {
    node = YAML::Node(YAML::NodeType::Sequence);
    for (const auto& item : value) node.push_back(yaml_from_json(item));
  } else if (value.is_string()) {
    node = value.get<std::string>();
  } else if (!value.is_null()) {
    node = value.dump();  // numbers and booleans, spelled as JSON spells them
  }
  return node;
}

}  // namespace

CalibrationInput read_calibration_pairs(const std::filesystem::path& file, const std::optional<ArmModel>& arm_override) {
  const std::string name = file.string();
  std::ifstream in(file);
  if (!in) throw std::runtime_error(name + ": cannot read the calibration pairs file");
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    // NaN and Infinity are not JSON, and a number beyond a double's range is an error: a file that holds them fails
    // here.
    throw std::invalid_argument(name + ": malformed JSON (" + e.what() + ")");
  }
  if (!root.is_object()) fail(name, "expected an object with a \"pairs\" list");
  for (const auto& [key, value] : root.items())
    if (key != "pairs" && key != "arm") fail(name + ": " + key, "unknown key (known: arm, pairs)");

  CalibrationInput input;
  if (arm_override) {
    input.arm = *arm_override;
  } else if (!root.contains("arm") || root["arm"].is_null()) {
    input.arm = panda();
  } else if (root["arm"].is_string()) {
    std::filesystem::path arm_file = root["arm"].get<std::string>();
    if (arm_file.is_relative()) arm_file = file.parent_path() / arm_file;
    input.arm = load_arm_model(arm_file);
  } else if (root["arm"].is_object()) {
    input.arm = parse_arm_model(yaml_from_json(root["arm"]), name);
  } else {
    fail(name + ": arm", "expected a YAML file name or an object with the keys of an arm: section");
  }

  if (!root.contains("pairs")) fail(name, "missing key \"pairs\"");
  const auto& list = root["pairs"];
  if (!list.is_array()) fail(name + ": pairs", "expected a list");
  if (list.size() < 3)
    fail(name + ": pairs", "eye-to-hand calibration needs at least 3 pairs, got " + std::to_string(list.size()));
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = name + ": pairs[" + std::to_string(i) + "]";
    const auto& item = list[i];
    if (!item.is_object()) fail(where, "expected an object");
    for (const auto& [key, value] : item.items())
      if (key != "joints" && key != "base_from_tcp" && key != "camera_from_marker")
        fail(where + "." + key, "unknown key (known: joints, base_from_tcp, camera_from_marker)");
    const bool has_joints = item.contains("joints"), has_pose = item.contains("base_from_tcp");
    if (has_joints == has_pose) fail(where, "give exactly one of \"joints\" and \"base_from_tcp\"");
    if (!item.contains("camera_from_marker")) fail(where, "missing key \"camera_from_marker\"");
    CalibrationPair pair;
    if (has_joints) {
      const auto& joints = item["joints"];
      if (!joints.is_array() || static_cast<int>(joints.size()) != input.arm.dof())
        fail(where + ".joints", "expected " + std::to_string(input.arm.dof()) + " joint angles for the arm \"" +
                                    input.arm.name + "\"");
      Eigen::VectorXd q(input.arm.dof());
      for (int k = 0; k < input.arm.dof(); ++k)
        q[k] = finite_json_number(joints[k], where + ".joints[" + std::to_string(k) + "]");
      pair.base_from_tcp = forward_kinematics(input.arm, q);
    } else {
      pair.base_from_tcp = pose_from_json(item["base_from_tcp"], where + ".base_from_tcp");
    }
    pair.camera_from_marker = pose_from_json(item["camera_from_marker"], where + ".camera_from_marker");
    input.pairs.push_back(pair);
  }
  return input;
}

nlohmann::json calibration_result_to_json(const CalibrationResult& result, const CalibrationOptions& options) {
  auto pose = [](const Eigen::Isometry3d& t) {
    const Eigen::Quaterniond q(t.linear());
    return nlohmann::json{{"matrix", pose_to_json(t)},
                          {"translation", {t.translation().x(), t.translation().y(), t.translation().z()}},
                          {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
  };
  auto stats = [](const ResidualStatistics& s) {
    return nlohmann::json{{"mean", s.mean}, {"median", s.median}, {"max", s.max}};
  };
  nlohmann::json pairs = nlohmann::json::array();
  for (size_t i = 0; i < result.translation_errors_mm.size(); ++i) {
    const bool outlier =
        std::find(result.outliers.begin(), result.outliers.end(), static_cast<int>(i)) != result.outliers.end();
    pairs.push_back({{"translation_mm", result.translation_errors_mm[i]},
                     {"rotation_deg", result.rotation_errors_deg[i]},
                     {"outlier", outlier}});
  }
  const char* loss = options.loss == RobustLoss::huber ? "huber" : options.loss == RobustLoss::cauchy ? "cauchy" : "none";
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  return {{"base_from_camera", pose(result.base_from_camera)},
          {"tcp_from_marker", pose(result.tcp_from_marker)},
          {"statistics",
           {{"translation_mm", stats(result.translation_mm)},
            {"rotation_deg", stats(result.rotation_deg)},
            {"outliers", result.outliers},
            {"outlier_threshold_mm", options.outlier_translation * 1e3},
            {"outlier_threshold_deg", options.outlier_rotation * kDeg}}},
          {"pairs", pairs},
          {"solver",
           {{"loss", loss},
            {"loss_scale", options.loss_scale},
            {"translation_sigma_mm", options.translation_sigma * 1e3},
            {"rotation_sigma_deg", options.rotation_sigma * kDeg},
            {"start", options.start == CalibrationStart::closed_form ? "closed_form" : "identity"},
            {"iterations", result.iterations},
            {"converged", result.converged},
            {"report", result.solver_report}}}};
}

void write_calibration_result(const std::filesystem::path& file, const CalibrationResult& result,
                              const CalibrationOptions& options) {
  write_file_atomically(file, calibration_result_to_json(result, options).dump(2) + "\n");
}

}  // namespace affctx::arm
