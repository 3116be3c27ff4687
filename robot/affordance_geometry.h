// From an affordance map and depth to metric geometry in the robot's base frame, per detected object and per
// affordance: centroid, principal axis, extents, height above the table; then the paper's targets: the grasp pose
// (grasp centre and a line fitted to the grasp pixels, the line taken in the base frame, which is the paper's
// "corrected by the camera-to-workspace rotation"), the place point of a contain or support region, and the tool's
// functional points (pound and scoop centres, the cutting edge) relative to the grasp.
//
// Nothing here knows the network: a detection is a box in full-image pixels, the label map (CV_8U, 0..7) may come
// from the predictor or the ground truth, the depth (CV_16U, mm, 0 = missing) is the frame's, at the camera's size.
// The base frame's z is up and the table is taken as level in it (horizontal means the base's xy plane); the table
// plane fitted from depth gives heights only. Whatever cannot be computed says so in a status and a message
// (these become the failure kinds of trial tables) rather than throwing; wrong inputs throw std::invalid_argument.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "robot/camera.h"
#include "robot/region_points.h"
#include "datasets/preprocess.h"
#include "datasets/umd_format.h"

namespace affctx::arm {

// One detected object: its box in the label and depth maps' pixels (columns x .. x + width - 1).
struct ObjectRegion {
  cv::Rect box;
};

// The pixels a datasets::Box (continuous [x1, x2) x [y1, y2)) covers, as a cv::Rect.
cv::Rect box_to_rect(const datasets::Box& box);

enum class GeometryStatus {
  kOk,
  kNoPixels,        // no pixel of the affordance inside the detection box
  kTooFewPoints,    // fewer than min_points of its pixels have usable depth
  kDegenerateAxis,  // its spread is near-isotropic: no direction to align to
  kNoTablePlane,    // no support plane found in the depth around the detection
};
const char* status_name(GeometryStatus status);  // "ok", "no_pixels", "too_few_points", ...

struct GeometryOptions {
  RegionPointsOptions points;
  int min_points = 20;            // points (pixels with inlier depth) below which no 3D geometry is computed
  double max_spread_ratio = 0.5;  // minor / major eigenvalue above which an axis is degenerate (a disc: ~1)
  double top_percentile = 0.95;   // the region's top: this quantile of its points' heights (robust to a stray
                                  // point, still at the rim of a cup seen obliquely)
  double top_band_m = 0.01;       // the region's top part: its points within this of the top (see top_centre)
};

// The table (support) plane in the base frame: points p with normal . p + offset = 0 (metres), normal unit and
// pointing to the camera's side. found == false: no plane (heights are not computed).
struct TablePlane {
  bool found = false;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;
  double tilt_deg = 0;  // between the normal and the base's +z: a check on the camera's calibration
  double height(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

// The planes of a frame's depth (CV_16U mm) as `camera` sees them: `found` when it was found with the camera's
// intrinsics at the depth's size (a prediction's own, from table-mode preprocessing), else found now. A frame's
// planes are found once; table_plane then chooses the support under each detection from them.
datasets::PlaneCandidates frame_planes(const cv::Mat& depth_mm, const Camera& camera,
                                       const datasets::PlaneCandidates* found = nullptr);

// The support chosen from the frame's planes near the centre of `roi` (the detection box, clipped to the image;
// nullptr: the image centre), converted from the camera frame in millimetres to the base frame in metres. Throws
// std::invalid_argument when the planes were found with other intrinsics or the box is off the image.
TablePlane table_plane(const datasets::PlaneCandidates& planes, const Camera& camera, const cv::Rect* roi = nullptr);
// The same on a depth map of its own (its planes found for this call).
TablePlane table_plane(const cv::Mat& depth_mm, const Camera& camera, const cv::Rect* roi = nullptr);

// One affordance of one detection. Always filled: affordance, status, message, counts. With pixels (>= 2): the
// paper's line fit on the pixels. With status kOk: everything 3D, in the base frame; then axis_status and
// height_status say whether the axis and the heights could be computed.
struct AffordanceGeometry {
  int affordance = 0;
  GeometryStatus status = GeometryStatus::kNoPixels;
  std::string message;                                          // why, when status is not kOk
  int pixels = 0, missing_depth = 0, outliers = 0, points = 0;  // pixels = points + missing_depth + outliers

  // The line fit on the pixels (least squares, i.e. PCA of (u, v)): centroid and unit direction, u >= 0.
  Eigen::Vector2d pixel_centroid = Eigen::Vector2d::Zero();
  Eigen::Vector2d pixel_axis = Eigen::Vector2d::UnitX();

  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // the mean of the points (the paper's grasp centre)
  double top_z = 0;                                    // top_percentile of the points' base z
  // The mean of the points within top_band_m below top_z: a plate's or turner's surface, a container's rim and
  // the top of its inner wall. (The mean of all of a container's points leans towards its far inner wall, the part
  // of the inside an oblique camera sees: by two thirds of the opening's radius on the 3D world's mugs.)
  Eigen::Vector3d top_centre = Eigen::Vector3d::Zero();
  // A circle fitted (least squares, horizontal) to those top points: a container's rim, whose centre is the
  // opening's centre even where the camera sees only the far half of the rim and inner wall (a thin steel pot's
  // near rim is a pixel wide). rim_found: the fit is a circle that those points fill out (its radius 0.3-0.8 of
  // their horizontal extent, its RMS residual under 20% of its radius); else rim_centre is top_centre.
  bool rim_found = false;
  Eigen::Vector3d rim_centre = Eigen::Vector3d::Zero();  // at top_z
  double rim_radius = 0;

  // The points projected on the horizontal plane: principal direction (unit, z = 0, x >= 0), eigenvalue ratio
  // (0: a line, 1: isotropic) and extents (max - min of the projections) along and across it.
  GeometryStatus axis_status = GeometryStatus::kNoPixels;
  std::string axis_message;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  double spread_ratio = 1;
  double extent_along = 0, extent_across = 0;
  // The same in 3D (a blade or handle tilted out of the table plane): principal direction (unit, agreeing with
  // `axis` in sign), the middle over the largest eigenvalue, and the segment on that line through the centroid
  // that spans the points.
  Eigen::Vector3d axis_3d = Eigen::Vector3d::UnitX();
  double spread_ratio_3d = 1;
  Eigen::Vector3d segment_start = Eigen::Vector3d::Zero(), segment_end = Eigen::Vector3d::Zero();

  // Heights above the table plane (metres), of the centroid and of the top (top_percentile of the points').
  GeometryStatus height_status = GeometryStatus::kNoTablePlane;
  std::string height_message;
  double height_centroid = 0, height_top = 0;

  bool ok() const { return status == GeometryStatus::kOk; }
};

// All seven affordances of one detection, and the table under it.
struct ObjectGeometry {
  cv::Rect box;  // clipped to the image
  TablePlane table;
  std::array<AffordanceGeometry, kNumLabels> affordances;  // index: label id 1..7 (0 unused)
  Eigen::Vector3d object_centroid = Eigen::Vector3d::Zero();         // the mean of all affordances' points
  int object_points = 0;

  const AffordanceGeometry& operator[](int id) const { return affordances.at(static_cast<size_t>(id)); }
};

// One affordance (1..7) of a detection, the table plane given (table_plane()). label: CV_8U, depth_mm: CV_16U,
// both the camera's size. Throws std::invalid_argument on another affordance id, type or size, or a box that
// does not overlap the image.
AffordanceGeometry affordance_geometry(const ObjectRegion& object, int affordance, const cv::Mat& label,
                                       const cv::Mat& depth_mm, const Camera& camera, const TablePlane& table,
                                       const GeometryOptions& options = {});

// The table plane around the box and every affordance of the detection; the plane chosen from `planes` (the
// frame's, frame_planes()) when given, else from the depth's own.
ObjectGeometry object_geometry(const ObjectRegion& object, const cv::Mat& label, const cv::Mat& depth_mm,
                               const Camera& camera, const GeometryOptions& options = {},
                               const datasets::PlaneCandidates* planes = nullptr);

// ---- targets ----

struct TargetOptions {
  double place_clearance_m = 0.02;  // above the contain region's rim or the support region's top
};

// A top-down grasp of a handle. The TCP's z axis points down (-z of the base); its y axis, the fingers' closing
// direction, lies in the horizontal plane across the handle axis; x = y cross z lies along the handle. Of the two
// yaws that do this (the gripper is symmetric) the one with x towards the base's +x (within 90 degrees; at exactly
// 90, towards +y), which keeps the last wrist joint near the middle of its range for a gripper looking out from
// the base. The position is the centroid of the grasp region's points (the paper's grasp centre: on a round handle
// seen from above it lies between the axis and the visible surface, inside the handle).
struct GraspTarget {
  GeometryStatus status = GeometryStatus::kNoPixels;
  std::string message;
  int affordance = kGrasp;
  Eigen::Isometry3d base_from_tcp = Eigen::Isometry3d::Identity();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  // Horizontal unit vector along the handle, from the grasp region towards the rest of the object's points (the
  // functional end); when the detection has no other points, as AffordanceGeometry::axis.
  Eigen::Vector3d handle_axis = Eigen::Vector3d::UnitX();
  double width = 0;   // the region's extent across the handle: how far the fingers must open at least
  double length = 0;  // its extent along the handle
  bool ok() const { return status == GeometryStatus::kOk; }
};
// affordance: kGrasp (a handle) or kWrapGrasp (a wall held around). Not kOk when the region has no points
// (status of the geometry) or no axis (kDegenerateAxis).
GraspTarget grasp_target(const ObjectGeometry& object, int affordance = kGrasp);

// Where to release an object into a container (kContain) or onto a support surface (kSupport): over the centre of
// a container's rim (AffordanceGeometry::rim_centre; top_centre where no rim circle is found) or of a support's top
// surface (top_centre: a plate, a turner), at the top (top_z) plus the clearance. The paper takes the mean of the
// region's pixels; over a deep container seen obliquely that lies towards the far inner wall, which is what the
// camera sees of the inside (on the 3D world's mugs, by two thirds of the opening's radius).
struct PlaceTarget {
  GeometryStatus status = GeometryStatus::kNoPixels;
  std::string message;
  int affordance = kContain;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double top_z = 0;         // base z of the region's top
  bool from_rim = false;    // kContain: whether the rim circle gave x, y
  bool has_height = false;  // whether the table plane was found
  double top_height = 0;    // the top's height above the table plane (when has_height)
  bool ok() const { return status == GeometryStatus::kOk; }
};
PlaceTarget place_target(const ObjectGeometry& object, int affordance, const TargetOptions& options = {});

// A tool's functional point (pound: the head's centre; scoop: the bowl's centre): the region's centroid, and
// where it lies relative to the grasp (when the grasp target is given and ok): the offset vector and its
// component along the handle axis (how far the point reaches beyond the hand along the tool).
struct FunctionalPoint {
  GeometryStatus status = GeometryStatus::kNoPixels;
  std::string message;
  int affordance = kPound;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  bool has_grasp = false;
  Eigen::Vector3d offset_from_grasp = Eigen::Vector3d::Zero();
  double along_tool_axis = 0;
  bool ok() const { return status == GeometryStatus::kOk; }
};
// affordance: kPound or kScoop (any affordance is accepted: the centre of its region).
FunctionalPoint functional_point(const ObjectGeometry& object, int affordance, const GraspTarget* grasp = nullptr);

// The cutting edge as the line of the cut region: the 3D principal axis through it, the midpoint and length of the
// segment spanning its points. The edge of a blade is one side of the region; at the region's width (2-4 cm for a
// knife) the midline is what the map and depth resolve without a model of the blade. With a grasp, the direction
// points away from the hand (towards the tip) and the midpoint's offset from the grasp is given as above. Not kOk
// when the region has no points or no horizontal axis (as the grasp).
struct CutEdge {
  GeometryStatus status = GeometryStatus::kNoPixels;
  std::string message;
  Eigen::Vector3d midpoint = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  double length = 0;
  bool has_grasp = false;
  Eigen::Vector3d offset_from_grasp = Eigen::Vector3d::Zero();
  double along_tool_axis = 0;
  bool ok() const { return status == GeometryStatus::kOk; }
};
CutEdge cut_edge(const ObjectGeometry& object, const GraspTarget* grasp = nullptr);

}  // namespace affctx::arm
