#include "robot/driver.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "robot/kinematics.h"
#include "core/atomic_file.h"

namespace affctx::arm {
namespace {

ExecutionResult refusal(const TrajectoryViolation& v, const std::string& driver) {
  return {false, driver + " refuses the trajectory: " + v.message, v.sample, v.joint};
}

void check_start(const ArmModel& model, const Eigen::VectorXd& q_start, const char* driver) {
  model.validate();
  if (!model.within_limits(q_start))
    throw std::invalid_argument(std::string(driver) + ": the start q is not " + std::to_string(model.dof()) +
                                " finite angles within the joint limits of " + model.name);
}

}  // namespace

// ---- SimulatedArm ----

SimulatedArm::SimulatedArm(ArmModel model, const Eigen::VectorXd& q_start, GripperState gripper)
    : model_(std::move(model)), q_(q_start), gripper_(gripper) {
  check_start(model_, q_start, "SimulatedArm");
  record(0.0, "start");
}

Eigen::Isometry3d SimulatedArm::tcp_pose() const { return forward_kinematics(model_, q_); }

void SimulatedArm::place_object(const std::string& name, const Eigen::Isometry3d& base_from_object) {
  if (name == held_) throw std::logic_error("SimulatedArm: \"" + name + "\" is held; release it first");
  free_objects_[name] = base_from_object;
}

void SimulatedArm::attach(const std::string& name, const Eigen::Isometry3d& base_from_object) {
  if (gripper_ != GripperState::closed)
    throw std::logic_error("SimulatedArm: cannot attach \"" + name + "\" with the gripper open");
  if (!held_.empty()) throw std::logic_error("SimulatedArm: already holding \"" + held_ + "\"");
  free_objects_.erase(name);
  held_ = name;
  tcp_from_held_ = tcp_pose().inverse() * base_from_object;
}

void SimulatedArm::grasp_on_close(const std::string& name, const Eigen::Isometry3d& base_from_object) {
  pending_grasp_ = std::make_pair(name, base_from_object);
}

std::optional<std::string> SimulatedArm::held_object() const {
  return held_.empty() ? std::nullopt : std::optional<std::string>(held_);
}

Eigen::Isometry3d SimulatedArm::object_pose(const std::string& name) const {
  if (!held_.empty() && name == held_) return tcp_pose() * tcp_from_held_;
  const auto it = free_objects_.find(name);
  if (it == free_objects_.end()) throw std::out_of_range("SimulatedArm: no object named \"" + name + "\"");
  return it->second;
}

std::optional<Eigen::Isometry3d> SimulatedArm::held_object_pose(int k) const {
  if (k < 0 || k >= static_cast<int>(log_.size()))
    throw std::out_of_range("SimulatedArm: log sample " + std::to_string(k) + " of " + std::to_string(log_.size()));
  if (log_[k].held.empty()) return std::nullopt;
  return log_[k].base_from_held;
}

void SimulatedArm::record(double time, const std::string& label) {
  ExecutedSample s;
  s.time = time;
  s.q = q_;
  s.base_from_tcp = tcp_pose();
  s.gripper = gripper_;
  s.label = label;
  s.held = held_;
  if (!held_.empty()) s.base_from_held = s.base_from_tcp * tcp_from_held_;
  log_.push_back(std::move(s));
}

ExecutionResult SimulatedArm::execute(const JointTrajectory& trajectory) {
  if (const auto v = check_trajectory(model_, trajectory, &q_, &gripper_)) return refusal(*v, "SimulatedArm");
  const double start = clock_;
  for (size_t k = 1; k < trajectory.samples.size(); ++k) {
    const TrajectorySample& sample = trajectory.samples[k];
    q_ = sample.q;
    if (sample.gripper != gripper_) {
      gripper_ = sample.gripper;
      if (gripper_ == GripperState::open && !held_.empty()) {
        free_objects_[held_] = tcp_pose() * tcp_from_held_;  // released where it is
        held_.clear();
      } else if (gripper_ == GripperState::closed && pending_grasp_ && held_.empty()) {
        free_objects_.erase(pending_grasp_->first);
        held_ = pending_grasp_->first;
        tcp_from_held_ = tcp_pose().inverse() * pending_grasp_->second;
        pending_grasp_.reset();
      }
    }
    clock_ = start + sample.time;
    record(clock_, sample.label);
  }
  return {true, "", -1, -1};
}

// ---- TrajectoryWriter ----

TrajectoryWriter::TrajectoryWriter(ArmModel model, std::filesystem::path file, const Eigen::VectorXd& q_start,
                                   GripperState gripper)
    : model_(std::move(model)), file_(std::move(file)), q_(q_start), gripper_(gripper) {
  check_start(model_, q_start, "TrajectoryWriter");
}

ExecutionResult TrajectoryWriter::execute(const JointTrajectory& trajectory) {
  if (const auto v = check_trajectory(model_, trajectory, &q_, &gripper_)) return refusal(*v, "TrajectoryWriter");
  std::string lines = lines_;
  const double start = clock_;
  // The very first sample is written once, as the program's start; later trajectories begin where it stands.
  for (size_t k = lines_.empty() ? 0 : 1; k < trajectory.samples.size(); ++k) {
    const TrajectorySample& s = trajectory.samples[k];
    nlohmann::json line{{"time", start + s.time},
                        {"joints", std::vector<double>(s.q.data(), s.q.data() + s.q.size())},
                        {"gripper", gripper_state_name(s.gripper)},
                        {"label", s.label}};
    lines += line.dump() + "\n";
  }
  write_file_atomically(file_, lines);  // throws std::runtime_error naming the file; state is then unchanged
  lines_ = std::move(lines);
  q_ = trajectory.samples.back().q;
  gripper_ = trajectory.samples.back().gripper;
  clock_ = start + trajectory.samples.back().time;
  return {true, "", -1, -1};
}

JointTrajectory read_trajectory_lines(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot read the trajectory file");
  JointTrajectory t;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (text.empty()) continue;
    const std::string where = file.string() + ":" + std::to_string(line);
    try {
      const nlohmann::json j = nlohmann::json::parse(text);
      TrajectorySample s;
      s.time = j.at("time").get<double>();
      const auto joints = j.at("joints").get<std::vector<double>>();
      s.q = Eigen::Map<const Eigen::VectorXd>(joints.data(), static_cast<Eigen::Index>(joints.size()));
      const std::string gripper = j.at("gripper").get<std::string>();
      if (gripper != "open" && gripper != "closed")
        throw std::invalid_argument("gripper must be \"open\" or \"closed\", got \"" + gripper + "\"");
      s.gripper = gripper == "open" ? GripperState::open : GripperState::closed;
      if (j.contains("label")) s.label = j["label"].get<std::string>();
      t.samples.push_back(std::move(s));
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument(where + ": " + e.what());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + ": " + e.what());
    }
  }
  return t;
}

}  // namespace affctx::arm
