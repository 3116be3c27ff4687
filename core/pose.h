// Rigid poses and 3-vectors as every part of the project writes and reads them in JSON: a pose is a 4x4 row-major
// matrix (four rows of four numbers; sixteen numbers in a row are read too), a point or direction [x, y, z].
// One reader checks every pose a file gives, so a scene, a calibration, a camera and the state keeper accept and
// refuse the same matrices.
#pragma once

#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

namespace affctx {

using Pose = Eigen::Isometry3d;  // maps a point of the child frame into the parent frame

// The largest |R^T R - I| entry a pose's rotation may have: a matrix typed with three decimals passes (its error is
// about 1e-3 at the most), a scaled or sheared one does not. Within it a matrix is snapped onto the nearest rotation.
constexpr double kPoseOrthonormalityTolerance = 1e-3;

// A 4x4 matrix as a rigid pose. Throws std::invalid_argument starting with `where` when a value is not finite, the
// last row is not 0 0 0 1, the rotation part is not orthonormal within the tolerance above, or it is a reflection.
// A rotation part orthonormal to 1e-9 is kept bit for bit; one within the tolerance is snapped (nearest_rotation).
Pose rigid_pose_from_matrix(const Eigen::Matrix4d& m, const std::string& where);

nlohmann::json vec3_to_json(const Eigen::Vector3d& v);
// [x, y, z] of finite numbers; throws std::invalid_argument naming `where` otherwise.
Eigen::Vector3d vec3_from_json(const nlohmann::json& j, const std::string& where);

nlohmann::json pose_to_json(const Pose& pose);
// Four rows of four numbers or sixteen numbers, row-major, checked by rigid_pose_from_matrix. Throws
// std::invalid_argument naming `where` (a file and key, say) and what is wrong.
Pose pose_from_json(const nlohmann::json& j, const std::string& where = "pose");

}  // namespace affctx
