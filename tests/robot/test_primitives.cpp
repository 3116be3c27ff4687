// Each action primitive, planned with IK and run on the simulated Panda, brings its point (the gripper for pick,
// the held object's reference point for the places, the tool's functional point for pound, cut and scoop) to its
// targets within 5 mm, with the waypoint sequence a person would script.
#include <gtest/gtest.h>

#include <cmath>

#include "robot/driver.h"
#include "robot/kinematics.h"
#include "robot/primitives.h"
#include "robot/trajectory.h"

namespace affctx::arm {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

// A top-down grasp at `p`: TCP z down, the fingers closing across a handle that runs along `handle` (horizontal).
Isometry3d top_down_grasp(const Vector3d& p, const Vector3d& handle) {
  const Vector3d x = Vector3d(handle.x(), handle.y(), 0).normalized();
  const Vector3d z = -Vector3d::UnitZ();
  const Vector3d y = z.cross(x);
  Isometry3d pose = Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = p;
  return pose;
}

// The last executed sample of the segment ending at waypoint `label`.
int sample_of(const SimulatedArm& arm, const std::string& label) {
  int found = -1;
  for (size_t k = 0; k < arm.log().size(); ++k)
    if (arm.log()[k].label == label) found = static_cast<int>(k);
  return found;
}

struct Executed {
  std::unique_ptr<SimulatedArm> arm;
  PlannedPath path;
};

// Plans the primitive from the ready pose and runs it. The object is picked at the grasp's close, at
// base_from_object; or, held_from_start, held from the start with base_from_object as its tcp_from_object.
Executed run(const Primitive& primitive, const Isometry3d& base_from_object, bool held_from_start) {
  const ArmModel model = panda();
  Executed r;
  const GripperState start = primitive.gripper_at_start;
  EXPECT_EQ(start, held_from_start ? GripperState::closed : GripperState::open) << primitive.name;
  r.arm = std::make_unique<SimulatedArm>(model, model.ready, start);
  if (held_from_start) {
    r.arm->attach("object", r.arm->tcp_pose() * base_from_object);  // here: tcp_from_object
  } else {
    r.arm->grasp_on_close("object", base_from_object);
  }
  r.path = plan_cartesian_path(model, model.ready, start, primitive.waypoints);
  EXPECT_TRUE(r.path.ok) << primitive.name << ": " << (r.path.failure ? r.path.failure->message : "");
  if (r.path.ok) {
    const ExecutionResult done = r.arm->execute(r.path.trajectory);
    EXPECT_TRUE(done.ok) << done.error;
  }
  return r;
}

// Where the primitive's point (fixed to the object from the grasp on) is at each contact, against the target.
void expect_contacts(const Primitive& primitive, const Executed& r, const Vector3d& object_from_point, bool on_object) {
  ASSERT_FALSE(primitive.contacts.empty());
  for (const Contact& c : primitive.contacts) {
    const std::string& label = primitive.waypoints[c.waypoint].label;
    const int k = sample_of(*r.arm, label);
    ASSERT_GE(k, 0) << label;
    Vector3d point;
    if (on_object) {
      const auto held = r.arm->held_object_pose(k);
      ASSERT_TRUE(held.has_value()) << label << ": the object is not held there";
      point = *held * object_from_point;
    } else {
      point = r.arm->log()[static_cast<size_t>(k)].base_from_tcp * primitive.tcp_from_point;
    }
    EXPECT_LT((point - c.target).norm(), 0.005) << primitive.name << " at " << label << ": " << point.transpose()
                                                << " vs " << c.target.transpose();
  }
}

TEST(Primitives, PickBringsTheGripperToTheGraspAndLifts) {
  const Isometry3d grasp = top_down_grasp({0.5, 0.1, 0.03}, {1, 0.3, 0});
  const Primitive p = pick(grasp);
  ASSERT_EQ(p.waypoints.size(), 4u);
  EXPECT_EQ(p.waypoints[2].gripper, GripperEvent::close);
  const Executed r = run(p, grasp, false);
  expect_contacts(p, r, Vector3d::Zero(), false);
  EXPECT_EQ(r.arm->gripper(), GripperState::closed);
  EXPECT_EQ(r.arm->held_object().value_or(""), "object");
  EXPECT_NEAR(r.arm->object_pose("object").translation().z(), 0.03 + PrimitiveOptions{}.lift_height, 0.005) << "lifted";
}

TEST(Primitives, PlaceInAndOnBringTheHeldObjectsBottomToThePlacePointAndRelease) {
  for (bool in : {true, false}) {
    // The cuboid is held 3 cm above its bottom centre; the carry orientation is a top-down grasp along x.
    const Isometry3d carry = top_down_grasp({0.45, -0.1, 0.2}, {1, 0, 0});
    const Vector3d tcp_from_bottom(0, 0, 0.03);
    const Isometry3d tcp_from_cube = Isometry3d::Identity();  // the cube's frame is the TCP's where it was grasped
    const Vector3d place_point(0.55, 0.15, 0.09);
    const Primitive p = in ? place_in(carry, place_point, tcp_from_bottom) : place_on(carry, place_point, tcp_from_bottom);
    EXPECT_EQ(p.name, in ? "place_in" : "place_on");
    const Executed r = run(p, tcp_from_cube, true);
    expect_contacts(p, r, tcp_from_bottom, true);
    EXPECT_FALSE(r.arm->held_object().has_value()) << "released";
    EXPECT_LT((r.arm->object_pose("object") * tcp_from_bottom - place_point).norm(), 0.005) << "left where placed";
  }
}

TEST(Primitives, PoundStrikesThePegWithThePoundPointThreeTimes) {
  // A hammer along +y: handle grasped at y = 0, head 16 cm further.
  const Isometry3d grasp = top_down_grasp({0.5, -0.08, 0.02}, {0, 1, 0});
  const Vector3d head(0.5, 0.08, 0.03);
  const Vector3d peg(0.4, 0.25, 0.06);
  const Primitive p = pound(grasp, head, peg);
  int strikes = 0;
  for (const Contact& c : p.contacts) strikes += (c.target - peg).norm() < 1e-12;
  EXPECT_EQ(strikes, 3);
  const Executed r = run(p, grasp, false);
  expect_contacts(p, r, grasp.inverse() * head, true);
}

TEST(Primitives, CutSlicesThroughTheStringAlongTheEdge) {
  const Isometry3d grasp = top_down_grasp({0.45, -0.05, 0.015}, {1, 0.2, 0});
  const Vector3d edge_mid(0.58, -0.024, 0.01);
  const Vector3d edge_dir = Vector3d(1, 0.2, 0).normalized();
  const Vector3d string_point(0.55, 0.2, 0.08);
  const Primitive p = cut(grasp, edge_mid, edge_dir, string_point);
  EXPECT_EQ(p.contacts.size(), 3u);
  const Executed r = run(p, grasp, false);
  expect_contacts(p, r, grasp.inverse() * edge_mid, true);
  // Each slice moves the edge along its own direction: the start and end of a stroke lie on the edge's line.
  const int start = sample_of(*r.arm, "down for slice 1"), end = sample_of(*r.arm, "slice 1 end");
  ASSERT_GE(start, 0);
  ASSERT_GE(end, 0);
  const Vector3d object_from_edge = grasp.inverse() * edge_mid;
  const Vector3d stroke = *r.arm->held_object_pose(end) * object_from_edge - *r.arm->held_object_pose(start) * object_from_edge;
  EXPECT_NEAR(stroke.norm(), PrimitiveOptions{}.slice_length, 0.005);
  EXPECT_GT(std::abs(stroke.normalized().dot(edge_dir)), 0.99);
}

TEST(Primitives, ScoopGoesIntoTheBeansAndToTheDestination) {
  const Isometry3d grasp = top_down_grasp({0.45, 0.0, 0.02}, {1, 0, 0});
  const Vector3d bowl_of_spoon(0.58, 0.0, 0.015);
  const Vector3d beans(0.5, -0.2, 0.04), destination(0.5, 0.2, 0.08);
  const Primitive p = scoop(grasp, bowl_of_spoon, beans, destination);
  ASSERT_EQ(p.contacts.size(), 2u);
  EXPECT_LT((p.contacts[0].target - (beans - PrimitiveOptions{}.scoop_depth * Vector3d::UnitZ())).norm(), 1e-12);
  EXPECT_LT((p.contacts[1].target - destination).norm(), 1e-12);
  const Executed r = run(p, grasp, false);
  expect_contacts(p, r, grasp.inverse() * bowl_of_spoon, true);
}

TEST(Primitives, RefuseBadInput) {
  const Isometry3d grasp = top_down_grasp({0.5, 0, 0.02}, {1, 0, 0});
  EXPECT_THROW(cut(grasp, {0.6, 0, 0.02}, Vector3d::UnitZ(), {0.5, 0.2, 0.05}), std::invalid_argument)
      << "a vertical edge cannot slice horizontally";
  EXPECT_THROW(pound(grasp, {NAN, 0, 0}, {0.5, 0.2, 0.05}), std::invalid_argument);
  PrimitiveOptions none;
  none.strikes = 0;
  EXPECT_THROW(pound(grasp, {0.6, 0, 0.02}, {0.5, 0.2, 0.05}, none), std::invalid_argument);
}

}  // namespace
}  // namespace affctx::arm
