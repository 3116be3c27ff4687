#include "core/pose.h"

#include <cmath>
#include <stdexcept>

#include "core/json_file.h"
#include "core/rotation.h"

namespace affctx {

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::invalid_argument(where + ": " + what);
}

}  // namespace

Pose rigid_pose_from_matrix(const Eigen::Matrix4d& m, const std::string& where) {
  if (!m.allFinite()) fail(where, "not a rigid transform: a value is not finite");
  const double bottom = (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff();
  if (bottom > 1e-6) fail(where, "not a rigid transform: the last row must be 0 0 0 1");
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double orthogonality = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > kPoseOrthonormalityTolerance)
    fail(where, "not a rigid transform: the rotation part is not orthonormal (R^T R differs from I by " +
                    std::to_string(orthogonality) + ")");
  if (r.determinant() < 0) fail(where, "not a rigid transform: the rotation part is a reflection");
  Pose pose = Pose::Identity();
  // Values typed with a few decimals are a rotation only approximately: use the nearest one.
  pose.linear() = orthogonality > 1e-9 ? nearest_rotation(r) : r;
  pose.translation() = m.topRightCorner<3, 1>();
  return pose;
}

nlohmann::json vec3_to_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Eigen::Vector3d vec3_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) fail(where, "expected [x, y, z], got " + j.dump());
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = finite_json_number(j[i], where + "[" + std::to_string(i) + "]");
  return v;
}

nlohmann::json pose_to_json(const Pose& pose) {
  nlohmann::json rows = nlohmann::json::array();
  const Eigen::Matrix4d m = pose.matrix();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

Pose pose_from_json(const nlohmann::json& j, const std::string& where) {
  Eigen::Matrix4d m;
  if (j.is_array() && j.size() == 4 && j[0].is_array()) {
    for (int r = 0; r < 4; ++r) {
      const nlohmann::json& row = j[r];
      if (!row.is_array() || row.size() != 4)
        fail(where, "expected four rows of four numbers (row " + std::to_string(r) + " is " + row.dump() + ")");
      for (int c = 0; c < 4; ++c)
        m(r, c) = finite_json_number(row[c], where + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
    }
  } else if (j.is_array() && j.size() == 16) {
    for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = finite_json_number(j[k], where + "[" + std::to_string(k) + "]");
  } else {
    fail(where, "expected a 4x4 row-major matrix (four rows of four numbers, or sixteen numbers)");
  }
  return rigid_pose_from_matrix(m, where);
}

}  // namespace affctx
