// The geometry on rendered frames of the 3D synthetic world, against the metric truth of their scene JSON. The
// ground-truth label map stands in for the prediction; the base frame is placed off the world's (shifted and
// turned about z) so the camera-to-base transform is exercised. Checked: the grasp point lies on the true handle
// (its signed distance, from sim::sdf of the part's geometry), the handle axis runs along the true handle's long
// axis projected on the table and points to the rest of the tool, the cutting edge runs along the knife's blade,
// the pound point lies on the head, and a container's place point lies over its opening at its rim's height.
#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "robot/affordance_geometry.h"
#include "trials/scene_truth.h"
#include "synth/synth.h"
#include "sim/scene_json.h"
#include "sim/shape.h"

namespace affctx::arm {
namespace {

using Eigen::Vector3d;

struct Rendered {
  datasets::RawFrame raw;
  Camera camera;
  std::vector<TruePart> parts;
  ObjectGeometry geometry;
};

Eigen::Isometry3d world_from_base() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Vector3d(-0.45, 0.2, 0);
  pose.linear() = rotation_from_rpy(0, 0, 0.6);
  return pose;
}

Rendered render(const std::string& category, int frame, bool noise) {
  datasets::SynthOptions options;
  options.seed = 31;
  options.frames_per_tool = 8;
  options.scene.depth_noise = noise;
  std::string json;
  Rendered r;
  r.raw = datasets::synth_frame(options, category, 1, frame, &json);
  const nlohmann::json scene = nlohmann::json::parse(json);
  r.camera = camera_from_scene(scene, world_from_base());
  r.parts = true_parts(scene, world_from_base());
  // A detector's box is looser than the label's tight box.
  cv::Rect box = box_to_rect(datasets::tight_box(r.raw.label));
  box = cv::Rect(box.x - 10, box.y - 10, box.width + 20, box.height + 20);
  r.geometry = object_geometry({box}, r.raw.label, r.raw.depth, r.camera);
  return r;
}

// The long axis of a handle: a round cone's a -> b, a flat handle's (prism) x axis.
Vector3d handle_direction(const TruePart& part) {
  if (part.shape.kind == sim::ShapeKind::kRoundCone)
    return part.base_from_part.linear() * (part.shape.b - part.shape.a);
  if (part.shape.kind == sim::ShapeKind::kPrism) return part.base_from_part.linear() * Vector3d::UnitX();
  ADD_FAILURE() << part.name << ": not a handle shape the test knows";
  return Vector3d::UnitX();
}

// The principal axis of a flat part's outline (a prism's polygon, holes ignored), from the outline's area sampled
// every 0.25 mm, in the base frame. A knife's outline is not symmetric about its x axis (a straight spine, the
// edge curving up to the tip): its principal axis is a few degrees off x, and so is any line fit to its pixels.
Vector3d outline_axis(const TruePart& part) {
  std::vector<cv::Point2f> polygon;
  for (const auto& v : part.shape.polygon) polygon.emplace_back(static_cast<float>(v.x()), static_cast<float>(v.y()));
  const cv::Rect2f bounds = cv::boundingRect(polygon);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d outer = Eigen::Matrix2d::Zero();
  int n = 0;
  for (float y = bounds.y; y <= bounds.y + bounds.height; y += 0.00025f)
    for (float x = bounds.x; x <= bounds.x + bounds.width; x += 0.00025f)
      if (cv::pointPolygonTest(polygon, cv::Point2f(x, y), false) >= 0) {
        const Eigen::Vector2d q(x, y);
        mean += q;
        outer += q * q.transpose();
        ++n;
      }
  mean /= n;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(outer / n - mean * mean.transpose());
  Eigen::Vector2d a = eig.eigenvectors().col(1);
  if (a.x() < 0) a = -a;  // heel to tip, as the outline runs along +x
  return part.base_from_part.linear() * Vector3d(a.x(), a.y(), 0);
}

Vector3d horizontal(const Vector3d& v) { return Vector3d(v.x(), v.y(), 0).normalized(); }

double angle_deg(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180 / M_PI;
}

struct Tolerance {
  double grasp_mm;  // the grasp, pound and cut points' signed distance from their true part's surface
  double axis_deg;  // the handle axis and the cutting edge's direction
  double place_mm;  // a place point off the container's axis
  double top_mm;    // the region's top off the container's rim
};

void check_handles(bool noise, const Tolerance& tol) {
  double worst_mm = -1e9, worst_deg = 0, worst_cut_deg = 0;
  int frames = 0;
  for (const std::string category : {"knife", "hammer", "spoon", "ladle", "trowel", "mallet"}) {
    for (const int frame : {1, 4}) {
      const Rendered r = render(category, frame, noise);
      const std::string what = category + " frame " + std::to_string(frame);
      std::vector<const TruePart*> handles, others;
      for (const TruePart& p : r.parts) (p.affordance == affctx::kGrasp ? handles : others).push_back(&p);
      ASSERT_EQ(handles.size(), 1u) << what;
      const TruePart& handle = *handles[0];
      const GraspTarget grasp = grasp_target(r.geometry);
      ASSERT_TRUE(grasp.ok()) << what << ": " << grasp.message;
      ++frames;
      const double surface_mm = handle.distance(grasp.position) * 1000;
      const Vector3d truth = horizontal(handle_direction(handle));
      const double axis_deg = angle_deg(grasp.handle_axis, truth);
      Vector3d rest = Vector3d::Zero();
      for (const TruePart* p : others) rest += p->centre() / others.size();
      const double towards = (rest - handle.centre()).dot(truth) > 0 ? 1 : -1;
      // Off the true axis in the table plane (the oblique view sees one side of a round handle more).
      const Vector3d d = grasp.position - handle.centre();
      const double lateral_mm = std::abs(d.dot(Vector3d::UnitZ().cross(truth))) * 1000;
      std::cout << std::fixed << std::setprecision(1) << (noise ? "noisy " : "exact ") << std::setw(17) << std::left
                << what << std::right << " grasp point " << std::setw(5) << surface_mm
                << " mm from the handle's surface (" << lateral_mm << " mm off its axis), axis " << std::setprecision(2)
                << axis_deg << " deg off, width " << std::setprecision(1) << grasp.width * 1000 << " mm, pixels "
                << r.geometry[affctx::kGrasp].pixels << "\n";
      EXPECT_LT(surface_mm, tol.grasp_mm) << what << ": the grasp point is off the handle";
      EXPECT_LT(axis_deg, tol.axis_deg) << what;
      EXPECT_GT(grasp.handle_axis.dot(truth) * towards, 0) << what << ": the handle axis points away from the tool";
      worst_mm = std::max(worst_mm, surface_mm);
      worst_deg = std::max(worst_deg, axis_deg);

      if (category == "knife") {
        const TruePart* blade = others[0];
        const CutEdge edge = cut_edge(r.geometry, &grasp);
        ASSERT_TRUE(edge.ok()) << what << ": " << edge.message;
        ASSERT_EQ(blade->shape.kind, sim::ShapeKind::kPrism);
        const Vector3d blade_x = outline_axis(*blade);
        const double cut_deg = angle_deg(edge.direction, blade_x);
        std::cout << "      cut edge " << std::setprecision(2) << cut_deg << " deg off the blade's outline axis ("
                  << angle_deg(edge.direction, blade->base_from_part.linear() * Vector3d::UnitX())
                  << " off its spine), midpoint " << std::setprecision(1) << blade->distance(edge.midpoint) * 1000
                  << " mm from it, length " << edge.length * 1000 << " mm, " << edge.along_tool_axis * 1000
                  << " mm beyond the grasp\n";
        EXPECT_LT(cut_deg, tol.axis_deg) << what;
        EXPECT_GT(edge.direction.dot(blade_x), 0) << what << ": the edge points back to the hand";
        EXPECT_LT(std::abs(blade->distance(edge.midpoint)), tol.grasp_mm / 1000) << what;
        EXPECT_GT(edge.along_tool_axis, 0.03) << what;
        worst_cut_deg = std::max(worst_cut_deg, cut_deg);
      }
      if (category == "hammer" || category == "mallet") {
        const FunctionalPoint pound = functional_point(r.geometry, affctx::kPound, &grasp);
        ASSERT_TRUE(pound.ok()) << what << ": " << pound.message;
        double on_head = 1;
        for (const TruePart* p : others) on_head = std::min(on_head, p->distance(pound.point));
        std::cout << "      pound point " << std::setprecision(1) << on_head * 1000 << " mm from the head, "
                  << pound.along_tool_axis * 1000 << " mm beyond the grasp along the handle\n";
        EXPECT_LT(on_head, tol.grasp_mm / 1000) << what;
        EXPECT_GT(pound.along_tool_axis, 0.03) << what;
      }
    }
  }
  std::cout << (noise ? "noisy" : "exact") << " depth, " << frames << " frames: worst grasp point " << worst_mm
            << " mm from the handle's surface (negative: inside), worst handle axis " << worst_deg
            << " deg, worst cut edge " << worst_cut_deg << " deg\n";
}

void check_containers(bool noise, const Tolerance& tol) {
  double worst_off = 0, worst_top = 0;
  for (const std::string category : {"bowl", "cup", "mug", "pot"}) {
    for (const int frame : {1, 4}) {
      const Rendered r = render(category, frame, noise);
      const std::string what = category + " frame " + std::to_string(frame);
      const TruePart* container = nullptr;
      for (const TruePart& p : r.parts)
        if (p.name == "bowl" || p.name == "wall") container = &p;
      ASSERT_NE(container, nullptr) << what;
      const PlaceTarget place = place_target(r.geometry, affctx::kContain);
      ASSERT_TRUE(place.ok()) << what << ": " << place.message;
      // The container's axis (its frame's z through its origin) where it reaches the place point's height.
      const Vector3d o = container->base_from_part.translation();
      const Vector3d axis = container->base_from_part.linear().col(2);
      const Vector3d on_axis = o + axis * ((place.position.z() - o.z()) / axis.z());
      const double off_axis = (place.position - on_axis).head<2>().norm();
      const double mean_off_axis = (r.geometry[affctx::kContain].centroid - on_axis).head<2>().norm();
      const sim::Shape& s = container->shape;
      const double opening = s.kind == sim::ShapeKind::kContainer
                                 ? s.radius_top - s.wall
                                 : std::sqrt(s.radius * s.radius - s.cut * s.cut) * s.scale.x() - s.wall;
      const double top_error_mm = (place.top_z - container->top_z()) * 1000;
      std::cout << std::fixed << std::setprecision(1) << (noise ? "noisy " : "exact ") << std::setw(13) << std::left
                << what << std::right << " place point " << off_axis * 1000 << " mm off the axis (opening radius "
                << opening * 1000 << " mm; the mean of all its points: " << mean_off_axis * 1000 << " mm), top "
                << top_error_mm << " mm off the rim\n";
      EXPECT_TRUE(place.from_rim) << what;
      EXPECT_LT(off_axis * 1000, tol.place_mm) << what << ": the place point is off the opening's centre";
      worst_off = std::max(worst_off, off_axis * 1000);
      worst_top = std::max(worst_top, std::abs(top_error_mm));
      EXPECT_LT(std::abs(top_error_mm), tol.top_mm) << what;
      EXPECT_NEAR(place.position.z() - place.top_z, 0.02, 1e-12);
      ASSERT_TRUE(place.has_height) << what << ": no table plane";
    }
  }
  std::cout << (noise ? "noisy" : "exact") << " depth: worst place point " << worst_off
            << " mm off the opening's centre, worst top " << worst_top << " mm off the rim\n";
}

TEST(GeometrySynth3d, GraspCutPoundOnExactDepth) { check_handles(false, {1.5, 1, 5, 5}); }
TEST(GeometrySynth3d, ContainPlaceOnExactDepth) { check_containers(false, {1.5, 1, 5, 5}); }
// With the Kinect's noise and holes: the same checks, with the margins noise needs.
TEST(GeometrySynth3d, GraspCutPoundOnNoisyDepth) { check_handles(true, {3, 2, 6, 8}); }
TEST(GeometrySynth3d, ContainPlaceOnNoisyDepth) { check_containers(true, {3, 2, 6, 8}); }

}  // namespace
}  // namespace affctx::arm
