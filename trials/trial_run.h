// What the single and the compound trials (trials/single_trials.cpp, trials/compound_trials.cpp) share inside
// trials/: the scene's camera and true objects, the simulated arm's log replayed on the truth, the trial's
// picture, the outcome. Not for use outside trials/ (run_trial in trials/trials.h is the entry point).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/random.h"
#include "model/predictor.h"
#include "robot/act.h"
#include "robot/camera.h"
#include "robot/driver.h"
#include "robot/primitives.h"
#include "sim/tabletop.h"
#include "trials/trial_checks.h"
#include "trials/trials.h"

namespace affctx::arm::trial_run {

// The object's grasp: its handle, else (a container, a bottle, a mouse) its wrap-grasp region.
int grasp_affordance(const TrueObject& o);

// The camera that rendered the scene, in the arm's base frame.
Camera scene_camera(const sim::TabletopScene& scene, const Eigen::Isometry3d& world_from_base);

// The index among the true objects of the first of `category`, -1 when none.
int find_category(const std::vector<TrueObject>& objects, const std::string& category);

// The true object (index into `objects`, -1: none) most of a detection's affordance pixels lie on.
int detection_object(const train::Prediction& prediction, int detection, int affordance, const cv::Mat& instance,
                     const std::vector<TrueObject>& objects);

// The TCP poses along a primitive's waypoints from `from` on, each segment in `steps` (translations interpolated;
// the primitives keep the orientation along a segment but for turns at a waypoint, taken at its end).
std::vector<Eigen::Isometry3d> swept_waypoints(const Primitive& primitive, size_t from, int steps = 8);

// The index of the primitive's first waypoint with that gripper event, or -1.
int event_waypoint(const Primitive& primitive, GripperEvent event);

// What the simulated arm's log says happened to the true objects. Each hold starts at a closing of the gripper:
// there the grasp is checked against the true object; when it holds, the object follows the hand (its true pose
// composed with the hand's motion since the closing), otherwise it stays where it was and the hold is a failure.
struct Replay {
  std::vector<SweptSample> samples;
  std::vector<Eigen::Isometry3d> final_poses;                  // per true object
  std::map<int, std::vector<Eigen::Isometry3d>> held_poses;    // per true object, its poses while held
  std::vector<Check> grasps;                                   // per closing on an object, in order
};

// grasp_on: the affordance every grasp is judged on (0: the object's handle, else its wrap-grasp region).
Replay replay(const SimulatedArm& arm, const std::map<std::string, int>& object_of_name,
              const std::vector<TrueObject>& objects, const TrialOptions& options, Rng& noise, int grasp_on = 0);

// The trial's picture: the prediction over the frame with the chosen points, the arm's path projected, the stage
// reached; beside it the frame with the true regions outlined.
cv::Mat trial_picture(const sim::TabletopFrame& frame, const train::Prediction& prediction, const ActOutcome* outcome,
                      const Camera& camera, const std::vector<SweptSample>& samples, const TrialResult& r);

// The trial's outcome: failed at a stage (the stages before it held), or done.
void fail(TrialResult& r, const std::string& stage, const std::string& kind, const std::string& message);
void succeed(TrialResult& r, const std::string& message);

// Moves the objects between perception and execution (the pose jitter option).
void jitter(std::vector<TrueObject>& objects, const TrialOptions& options, Rng& noise);

// Lets an object the arm released come to rest: lowered straight down until one of its surface points touches the
// table top or another object's surface (the points within 6 mm horizontally below it). No tilting: a knife laid
// across a bowl rests on its rim, level.
void settle(std::vector<TrueObject>& objects, size_t k);

// The single tasks (seen, multiple, unseen, task: trials/single_trials.cpp) and the compound ones (pddl:
// trials/compound_trials.cpp), filling r's outcome, log and picture.
void run_single(TrialResult& r, const sim::TabletopScene& scene, const sim::TabletopFrame& frame,
                const TrialMethod& method, const TrialOptions& options, Rng& noise);
void run_compound(TrialResult& r, sim::TabletopScene scene, sim::TabletopFrame frame, const TrialMethod& method,
                  const TrialOptions& options, Rng& noise);

}  // namespace affctx::arm::trial_run
