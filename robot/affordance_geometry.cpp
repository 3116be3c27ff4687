#include "robot/affordance_geometry.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "core/statistics.h"

namespace affctx::arm {

cv::Rect box_to_rect(const datasets::Box& box) {
  const int x1 = static_cast<int>(std::floor(box[0])), y1 = static_cast<int>(std::floor(box[1]));
  const int x2 = static_cast<int>(std::ceil(box[2])), y2 = static_cast<int>(std::ceil(box[3]));
  return {x1, y1, std::max(0, x2 - x1), std::max(0, y2 - y1)};
}

const char* status_name(GeometryStatus status) {
  switch (status) {
    case GeometryStatus::kOk: return "ok";
    case GeometryStatus::kNoPixels: return "no_pixels";
    case GeometryStatus::kTooFewPoints: return "too_few_points";
    case GeometryStatus::kDegenerateAxis: return "degenerate_axis";
    case GeometryStatus::kNoTablePlane: return "no_table_plane";
  }
  return "?";
}

datasets::PlaneCandidates frame_planes(const cv::Mat& depth_mm, const Camera& camera,
                                       const datasets::PlaneCandidates* found) {
  if (depth_mm.type() != CV_16U) throw std::invalid_argument("table_plane: the depth map must be CV_16U (mm)");
  const CameraIntrinsics& k = camera.intrinsics;
  if (found && found->fit && found->size == depth_mm.size() && found->intrinsics.same_projection(k)) return *found;
  cv::Mat depth_f;
  depth_mm.convertTo(depth_f, CV_32F);
  return datasets::find_planes(depth_f, k);
}

TablePlane table_plane(const datasets::PlaneCandidates& planes, const Camera& camera, const cv::Rect* roi) {
  if (!planes.intrinsics.same_projection(camera.intrinsics))
    throw std::invalid_argument("table_plane: the planes were found with another camera than this one");
  cv::Rect clipped;
  if (roi) {
    clipped = *roi & cv::Rect(0, 0, planes.size.width, planes.size.height);
    if (clipped.empty()) throw std::invalid_argument("table_plane: the box does not overlap the depth map");
  }
  const datasets::SupportPlane plane = datasets::choose_support(planes, roi ? &clipped : nullptr);
  TablePlane out;
  if (!plane.found()) return out;
  // Camera frame, mm: n . X + offset_mm = 0, so X0 = -offset_mm n lies on the plane; both map rigidly to the base.
  const Eigen::Vector3d n_camera(plane.normal[0], plane.normal[1], plane.normal[2]);
  const Eigen::Vector3d on_plane = camera.base_from_camera * (-plane.offset_mm / 1000.0 * n_camera);
  out.found = true;
  out.normal = (camera.base_from_camera.linear() * n_camera).normalized();
  out.offset = -out.normal.dot(on_plane);
  out.tilt_deg = std::acos(std::clamp(out.normal.z(), -1.0, 1.0)) * 180 / M_PI;
  return out;
}

TablePlane table_plane(const cv::Mat& depth_mm, const Camera& camera, const cv::Rect* roi) {
  return table_plane(frame_planes(depth_mm, camera), camera, roi);
}

namespace {

std::string name_of(int affordance) { return affctx::affordance_names()[static_cast<size_t>(affordance)]; }

std::string box_text(const cv::Rect& box) {
  std::ostringstream s;
  s << "box (" << box.x << ", " << box.y << ", " << box.width << " x " << box.height << ")";
  return s.str();
}

void check_frame(int affordance, const cv::Mat& label, const cv::Mat& depth_mm, const Camera& camera) {
  if (affordance < 1 || affordance > kNumAffordances)
    throw std::invalid_argument("affordance_geometry: affordance id " + std::to_string(affordance) + " is not 1..7");
  if (label.type() != CV_8U) throw std::invalid_argument("affordance_geometry: the label map must be CV_8U");
  if (depth_mm.type() != CV_16U) throw std::invalid_argument("affordance_geometry: the depth map must be CV_16U (mm)");
  if (label.size() != depth_mm.size() || label.cols != camera.intrinsics.width || label.rows != camera.intrinsics.height)
    throw std::invalid_argument("affordance_geometry: label " + std::to_string(label.cols) + "x" +
                                std::to_string(label.rows) + ", depth " + std::to_string(depth_mm.cols) + "x" +
                                std::to_string(depth_mm.rows) + " and camera " + std::to_string(camera.intrinsics.width) + "x" +
                                std::to_string(camera.intrinsics.height) + " must agree");
}

// The 2D line fit of the paper on the pixels themselves.
void fit_pixel_line(const cv::Mat& label, int affordance, const cv::Rect& box, AffordanceGeometry* g) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d outer = Eigen::Matrix2d::Zero();
  int n = 0;
  for (int v = box.y; v < box.y + box.height; ++v) {
    const uint8_t* row = label.ptr<uint8_t>(v);
    for (int u = box.x; u < box.x + box.width; ++u) {
      if (row[u] != affordance) continue;
      const Eigen::Vector2d p(u, v);
      sum += p;
      outer += p * p.transpose();
      ++n;
    }
  }
  if (n == 0) return;
  g->pixel_centroid = sum / n;
  if (n < 2) return;
  const Eigen::Matrix2d cov = outer / n - g->pixel_centroid * g->pixel_centroid.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  Eigen::Vector2d axis = eig.eigenvectors().col(1);
  if (axis.x() < 0 || (axis.x() == 0 && axis.y() < 0)) axis = -axis;
  g->pixel_axis = axis;
}

// Kasa's algebraic circle fit, x^2 + y^2 + D x + E y + F = 0 in least squares, on the horizontal coordinates of
// the points at or above `floor_z`, centred on their mean for conditioning.
void fit_rim(const std::vector<Eigen::Vector3d>& points, double floor_z, AffordanceGeometry* g) {
  g->rim_centre = Eigen::Vector3d(g->top_centre.x(), g->top_centre.y(), g->top_z);
  std::vector<Eigen::Vector2d> q;
  for (const auto& x : points)
    if (x.z() >= floor_z) q.push_back(x.head<2>() - g->top_centre.head<2>());
  if (q.size() < 10) return;
  Eigen::MatrixXd a(q.size(), 3);
  Eigen::VectorXd b(q.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < q.size(); ++i) {
    a.row(static_cast<long>(i)) << q[i].x(), q[i].y(), 1;
    b[static_cast<long>(i)] = -q[i].squaredNorm();
    cov += q[i] * q[i].transpose();
  }
  const Eigen::Vector3d def = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector2d centre = -def.head<2>() / 2;
  const double r2 = centre.squaredNorm() - def[2];
  if (!(r2 > 0)) return;
  const double radius = std::sqrt(r2);
  // The points' horizontal extent along their principal direction: a full or half ring spans its diameter.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d major = eig.eigenvectors().col(1);
  double lo = 1e300, hi = -1e300, residual = 0;
  for (const auto& x : q) {
    lo = std::min(lo, x.dot(major)), hi = std::max(hi, x.dot(major));
    residual += std::pow((x - centre).norm() - radius, 2);
  }
  const double extent = hi - lo, rms = std::sqrt(residual / q.size());
  if (radius < 0.3 * extent || radius > 0.8 * extent || rms > 0.2 * radius) return;
  g->rim_found = true;
  g->rim_radius = radius;
  g->rim_centre = Eigen::Vector3d(g->top_centre.x() + centre.x(), g->top_centre.y() + centre.y(), g->top_z);
}

// The points' centroid, the top of the region (a high quantile of z), the centre of the points near that top,
// and the rim fitted to those.
void measure_top(const std::vector<Eigen::Vector3d>& p, double n, const GeometryOptions& options,
                 AffordanceGeometry* g) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& x : p) mean += x;
  mean /= n;
  g->centroid = mean;
  std::vector<double> z(p.size());
  for (size_t i = 0; i < p.size(); ++i) z[i] = p[i].z();
  g->top_z = quantile(z, options.top_percentile);
  int in_top = 0;
  for (const auto& x : p)
    if (x.z() >= g->top_z - options.top_band_m) {
      g->top_centre += x;
      ++in_top;
    }
  g->top_centre /= in_top;  // at least the points at or above the quantile
  fit_rim(p, g->top_z - options.top_band_m, g);
}

// The points' covariances about their mean: horizontal (the base's xy plane, z is up there) and in 3D.
struct Spread {
  Eigen::Matrix2d horizontal;
  Eigen::Matrix3d full;
};

Spread spread_about(const std::vector<Eigen::Vector3d>& p, const Eigen::Vector3d& mean, double n) {
  Eigen::Matrix2d cov2 = Eigen::Matrix2d::Zero();
  Eigen::Matrix3d cov3 = Eigen::Matrix3d::Zero();
  for (const auto& x : p) {
    const Eigen::Vector3d d = x - mean;
    cov2 += d.head<2>() * d.head<2>().transpose();
    cov3 += d * d.transpose();
  }
  cov2 /= n;
  cov3 /= n;
  return {cov2, cov3};
}

// The horizontal axis: the major direction of the horizontal spread (pointing to +x), the extents along and
// across it, and whether the spread is elongated enough to have an axis at all.
void fit_horizontal_axis(const std::vector<Eigen::Vector3d>& p, const Eigen::Vector3d& mean,
                         const Eigen::Matrix2d& cov2, const std::string& name, const GeometryOptions& options,
                         AffordanceGeometry* g) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig2(cov2);
  const double major = eig2.eigenvalues()[1], minor = eig2.eigenvalues()[0];
  g->spread_ratio = major > 0 ? std::max(0.0, minor) / major : 1.0;
  Eigen::Vector2d a2 = eig2.eigenvectors().col(1);
  if (a2.x() < 0 || (a2.x() == 0 && a2.y() < 0)) a2 = -a2;
  g->axis = Eigen::Vector3d(a2.x(), a2.y(), 0);
  const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(g->axis);
  double lo = 1e300, hi = -1e300, lo_x = 1e300, hi_x = -1e300;
  for (const auto& x : p) {
    const double t = (x - mean).dot(g->axis), s = (x - mean).dot(across);
    lo = std::min(lo, t), hi = std::max(hi, t);
    lo_x = std::min(lo_x, s), hi_x = std::max(hi_x, s);
  }
  g->extent_along = hi - lo;
  g->extent_across = hi_x - lo_x;
  if (g->spread_ratio > options.max_spread_ratio) {
    g->axis_status = GeometryStatus::kDegenerateAxis;
    std::ostringstream s;
    s << name << ": no axis: the horizontal spread is near-isotropic (eigenvalue ratio " << g->spread_ratio << " > "
      << options.max_spread_ratio << ")";
    g->axis_message = s.str();
  } else {
    g->axis_status = GeometryStatus::kOk;
  }
}

// The 3D axis: the major direction of the full spread (turned to agree with the horizontal axis) and the
// segment the points span along it.
void fit_3d_axis(const std::vector<Eigen::Vector3d>& p, const Eigen::Vector3d& mean, const Eigen::Matrix3d& cov3,
                 AffordanceGeometry* g) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig3(cov3);
  const Eigen::Vector3d l3 = eig3.eigenvalues();
  g->spread_ratio_3d = l3[2] > 0 ? std::max(0.0, l3[1]) / l3[2] : 1.0;
  Eigen::Vector3d a3 = eig3.eigenvectors().col(2);
  const double agree = a3.dot(g->axis);
  if (agree < 0 || (agree == 0 && a3.z() < 0)) a3 = -a3;
  g->axis_3d = a3;
  double lo3 = 1e300, hi3 = -1e300;
  for (const auto& x : p) {
    const double t = (x - mean).dot(a3);
    lo3 = std::min(lo3, t), hi3 = std::max(hi3, t);
  }
  g->segment_start = mean + lo3 * a3;
  g->segment_end = mean + hi3 * a3;
}

}  // namespace

AffordanceGeometry affordance_geometry(const ObjectRegion& object, int affordance, const cv::Mat& label,
                                       const cv::Mat& depth_mm, const Camera& camera, const TablePlane& table,
                                       const GeometryOptions& options) {
  check_frame(affordance, label, depth_mm, camera);
  const cv::Rect box = object.box & cv::Rect(0, 0, label.cols, label.rows);
  if (box.empty())
    throw std::invalid_argument("affordance_geometry: the " + box_text(object.box) + " does not overlap the image");
  AffordanceGeometry g;
  g.affordance = affordance;
  const std::string name = name_of(affordance);
  const RegionPoints points = label_points(label, affordance, box, depth_mm, camera, options.points);
  g.pixels = points.region_pixels;
  g.missing_depth = points.missing_depth;
  g.outliers = points.outliers;
  g.points = static_cast<int>(points.size());
  if (g.pixels == 0) {
    g.status = GeometryStatus::kNoPixels;
    g.message = name + ": no pixels labelled " + name + " in the detection " + box_text(box);
    g.axis_message = g.height_message = g.message;
    return g;
  }
  fit_pixel_line(label, affordance, box, &g);
  if (g.points < std::max(options.min_points, 2)) {
    g.status = GeometryStatus::kTooFewPoints;
    std::ostringstream s;
    s << name << ": " << g.points << " of its " << g.pixels << " pixels have usable depth (" << g.missing_depth
      << " without depth, " << g.outliers << " depth outliers); at least " << std::max(options.min_points, 2)
      << " needed";
    g.message = g.axis_message = g.height_message = s.str();
    return g;
  }
  g.status = GeometryStatus::kOk;
  const auto& p = points.base;
  const double n = static_cast<double>(p.size());
  measure_top(p, n, options, &g);
  const Eigen::Vector3d mean = g.centroid;
  const Spread spread = spread_about(p, mean, n);
  fit_horizontal_axis(p, mean, spread.horizontal, name, options, &g);
  fit_3d_axis(p, mean, spread.full, &g);
  if (table.found) {
    g.height_status = GeometryStatus::kOk;
    g.height_centroid = table.height(mean);
    std::vector<double> h(p.size());
    for (size_t i = 0; i < p.size(); ++i) h[i] = table.height(p[i]);
    g.height_top = quantile(h, options.top_percentile);
  } else {
    g.height_status = GeometryStatus::kNoTablePlane;
    g.height_message = name + ": no table plane found in the depth around the detection " + box_text(box);
  }
  return g;
}

ObjectGeometry object_geometry(const ObjectRegion& object, const cv::Mat& label, const cv::Mat& depth_mm,
                               const Camera& camera, const GeometryOptions& options,
                               const datasets::PlaneCandidates* planes) {
  check_frame(1, label, depth_mm, camera);
  ObjectGeometry out;
  out.box = object.box & cv::Rect(0, 0, label.cols, label.rows);
  if (out.box.empty())
    throw std::invalid_argument("object_geometry: the " + box_text(object.box) + " does not overlap the image");
  out.table = planes ? table_plane(*planes, camera, &out.box) : table_plane(depth_mm, camera, &out.box);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int id = 1; id <= kNumAffordances; ++id) {
    AffordanceGeometry& g = out.affordances[static_cast<size_t>(id)];
    g = affordance_geometry(object, id, label, depth_mm, camera, out.table, options);
    if (g.ok()) {
      sum += g.centroid * g.points;
      out.object_points += g.points;
    }
  }
  out.affordances[0].message = "background is not an affordance";
  if (out.object_points > 0) out.object_centroid = sum / out.object_points;
  return out;
}

namespace {

template <typename Target>
bool take_status(const AffordanceGeometry& g, bool needs_axis, Target* t) {
  if (!g.ok()) {
    t->status = g.status;
    t->message = g.message;
    return false;
  }
  if (needs_axis && g.axis_status != GeometryStatus::kOk) {
    t->status = g.axis_status;
    t->message = g.axis_message;
    return false;
  }
  t->status = GeometryStatus::kOk;
  return true;
}

const AffordanceGeometry& checked(const ObjectGeometry& object, int affordance, const char* who) {
  if (affordance < 1 || affordance > kNumAffordances)
    throw std::invalid_argument(std::string(who) + ": affordance id " + std::to_string(affordance) + " is not 1..7");
  return object[affordance];
}

}  // namespace

GraspTarget grasp_target(const ObjectGeometry& object, int affordance) {
  const AffordanceGeometry& g = checked(object, affordance, "grasp_target");
  GraspTarget t;
  t.affordance = affordance;
  if (!take_status(g, true, &t)) return t;
  t.position = g.centroid;
  t.width = g.extent_across;
  t.length = g.extent_along;
  // Towards the rest of the tool: the other affordances' points, the grasp's own excluded.
  t.handle_axis = g.axis;
  const int others = object.object_points - g.points;
  if (others > 0) {
    const Eigen::Vector3d rest = (object.object_centroid * object.object_points - g.centroid * g.points) / others;
    if ((rest - g.centroid).dot(g.axis) < 0) t.handle_axis = -g.axis;
  }
  Eigen::Vector3d x = g.axis;  // x >= 0 by construction of AffordanceGeometry::axis
  const Eigen::Vector3d z = -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d y = z.cross(x);
  t.base_from_tcp.linear().col(0) = x;
  t.base_from_tcp.linear().col(1) = y;
  t.base_from_tcp.linear().col(2) = z;
  t.base_from_tcp.translation() = t.position;
  return t;
}

PlaceTarget place_target(const ObjectGeometry& object, int affordance, const TargetOptions& options) {
  const AffordanceGeometry& g = checked(object, affordance, "place_target");
  PlaceTarget t;
  t.affordance = affordance;
  if (!take_status(g, false, &t)) return t;
  t.top_z = g.top_z;
  t.from_rim = affordance == kContain && g.rim_found;
  const Eigen::Vector3d over = t.from_rim ? g.rim_centre : g.top_centre;
  t.position = Eigen::Vector3d(over.x(), over.y(), g.top_z + options.place_clearance_m);
  t.has_height = g.height_status == GeometryStatus::kOk;
  if (t.has_height) t.top_height = g.height_top;
  return t;
}

FunctionalPoint functional_point(const ObjectGeometry& object, int affordance, const GraspTarget* grasp) {
  const AffordanceGeometry& g = checked(object, affordance, "functional_point");
  FunctionalPoint t;
  t.affordance = affordance;
  if (!take_status(g, false, &t)) return t;
  t.point = g.centroid;
  if (grasp && grasp->ok()) {
    t.has_grasp = true;
    t.offset_from_grasp = t.point - grasp->position;
    t.along_tool_axis = t.offset_from_grasp.dot(grasp->handle_axis);
  }
  return t;
}

CutEdge cut_edge(const ObjectGeometry& object, const GraspTarget* grasp) {
  const AffordanceGeometry& g = object[kCut];
  CutEdge t;
  if (!take_status(g, true, &t)) return t;
  t.midpoint = (g.segment_start + g.segment_end) / 2;
  t.direction = g.axis_3d;
  t.length = (g.segment_end - g.segment_start).norm();
  if (grasp && grasp->ok()) {
    t.has_grasp = true;
    t.offset_from_grasp = t.midpoint - grasp->position;
    if (t.offset_from_grasp.dot(t.direction) < 0) t.direction = -t.direction;
    t.along_tool_axis = t.offset_from_grasp.dot(grasp->handle_axis);
  }
  return t;
}

}  // namespace affctx::arm
