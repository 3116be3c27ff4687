// ArmDriver: what executes a JointTrajectory. Every driver checks the trajectory with check_trajectory() first and
// refuses it whole (nothing moves, nothing is written) when a sample breaks a joint or velocity limit, does not
// start where the arm is, or has a bad time; the refusal names the sample and the joint.
//   SimulatedArm: a kinematic arm that runs the samples and carries a grasped object rigidly.
//   TrajectoryWriter: writes the samples as JSON lines for a real driver to replay.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "robot/arm_model.h"
#include "robot/trajectory.h"

namespace affctx::arm {

struct ExecutionResult {
  bool ok = false;
  std::string error;  // empty when ok
  int sample = -1;    // the refused sample, -1 when ok or not about one sample
  int joint = -1;     // the offending joint (0-based), -1 when not about one joint
};

class ArmDriver {
 public:
  virtual ~ArmDriver() = default;
  // Runs the trajectory, which must start at current_joints() with the gripper as gripper() is.
  virtual ExecutionResult execute(const JointTrajectory& trajectory) = 0;
  virtual Eigen::VectorXd current_joints() const = 0;
  virtual GripperState gripper() const = 0;
};

// One executed sample as SimulatedArm saw it.
struct ExecutedSample {
  double time = 0.0;  // s since the arm was created (trajectories follow each other)
  Eigen::VectorXd q;
  Eigen::Isometry3d base_from_tcp = Eigen::Isometry3d::Identity();
  GripperState gripper = GripperState::open;
  std::string label;
  std::string held;  // the held object's name, empty when none
  Eigen::Isometry3d base_from_held = Eigen::Isometry3d::Identity();  // its pose, when one is held
};

// A kinematic arm. Objects are rigid frames in the base: place_object() puts a free one in the world. A held
// object moves with the TCP, base_from_object = base_from_tcp * tcp_from_object, tcp_from_object fixed at the grasp.
// Grasping: attach() holds an object now (the gripper must be closed); grasp_on_close() names the object the next
// open -> closed change during execute() takes. Opening the gripper releases the held object where it is.
class SimulatedArm final : public ArmDriver {
 public:
  SimulatedArm(ArmModel model, const Eigen::VectorXd& q_start, GripperState gripper = GripperState::open);

  ExecutionResult execute(const JointTrajectory& trajectory) override;
  Eigen::VectorXd current_joints() const override { return q_; }
  GripperState gripper() const override { return gripper_; }

  Eigen::Isometry3d tcp_pose() const;
  void place_object(const std::string& name, const Eigen::Isometry3d& base_from_object);
  // Throws std::logic_error when the gripper is open or another object is held.
  void attach(const std::string& name, const Eigen::Isometry3d& base_from_object);
  void grasp_on_close(const std::string& name, const Eigen::Isometry3d& base_from_object);
  std::optional<std::string> held_object() const;
  // The object's pose now (held or free); throws std::out_of_range for an unknown name.
  Eigen::Isometry3d object_pose(const std::string& name) const;

  // Every executed sample, the start state first.
  const std::vector<ExecutedSample>& log() const { return log_; }
  // The held object's pose at log sample k; nullopt when nothing was held there.
  std::optional<Eigen::Isometry3d> held_object_pose(int k) const;

 private:
  void record(double time, const std::string& label);

  ArmModel model_;
  Eigen::VectorXd q_;
  GripperState gripper_;
  std::map<std::string, Eigen::Isometry3d> free_objects_;  // base_from_object
  std::string held_;
  Eigen::Isometry3d tcp_from_held_ = Eigen::Isometry3d::Identity();
  std::optional<std::pair<std::string, Eigen::Isometry3d>> pending_grasp_;
  double clock_ = 0.0;
  std::vector<ExecutedSample> log_;
};

// Writes every executed trajectory to one JSON-lines file, one object per sample:
//   {"time": s, "joints": [q1, ..., qn], "gripper": "open" | "closed", "label": "..."}
// times continuing from one trajectory to the next (a trajectory's first sample, equal to the previous end, is not
// repeated). The file is rewritten atomically after each execute(), so a reader sees whole programs only.
class TrajectoryWriter final : public ArmDriver {
 public:
  TrajectoryWriter(ArmModel model, std::filesystem::path file, const Eigen::VectorXd& q_start,
                   GripperState gripper = GripperState::open);

  ExecutionResult execute(const JointTrajectory& trajectory) override;
  Eigen::VectorXd current_joints() const override { return q_; }
  GripperState gripper() const override { return gripper_; }
  const std::filesystem::path& file() const { return file_; }

 private:
  ArmModel model_;
  std::filesystem::path file_;
  Eigen::VectorXd q_;
  GripperState gripper_;
  double clock_ = 0.0;
  std::string lines_;
};

// Reads a TrajectoryWriter file back; throws std::invalid_argument naming file:line for a malformed line.
JointTrajectory read_trajectory_lines(const std::filesystem::path& file);

}  // namespace affctx::arm
