#include "planning/pipeline.h"

#include <algorithm>
#include <cstddef>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "robot/kinematics.h"

namespace affctx::arm {

DetectionNames name_detections(const train::Prediction& prediction, const std::vector<ClassDetection>& classes,
                               const AssociationOptions& options) {
  DetectionNames names;
  std::vector<Box> boxes;
  for (const auto& o : prediction.objects) boxes.push_back(o.box);
  names.association = associate(boxes, classes, options);
  names.categories.assign(prediction.objects.size(), "");
  for (size_t i = 0; i < prediction.objects.size(); ++i)
    if (names.association.class_of_object[i] >= 0)
      names.categories[i] = classes[names.association.class_of_object[i]].category;
  for (int i : names.association.unmatched_objects) {
    std::ostringstream line;
    line << "detection #" << i + 1 << " has no class box (IoU >= " << options.min_iou << ")";
    names.report.push_back(line.str());
  }
  for (int k : names.association.unmatched_classes) {
    std::ostringstream line;
    line << "class box " << k + 1 << " (" << classes[k].category << ", score " << classes[k].score
         << ") matches no affordance detection";
    names.report.push_back(line.str());
  }
  return names;
}

FrameGeometry frame_geometry(const train::Prediction& prediction, const cv::Mat& depth_mm, const Camera& camera,
                             const GeometryOptions& options) {
  FrameGeometry out;
  if (prediction.objects.empty()) return out;
  // The frame's planes once; each detection's support is chosen from them.
  const datasets::PlaneCandidates planes =
      frame_planes(depth_mm, camera.resized(depth_mm.cols, depth_mm.rows), &prediction.support_planes);
  for (size_t i = 0; i < prediction.objects.size(); ++i) {
    const ObjectGeometry g = detection_geometry(prediction, static_cast<int>(i), depth_mm, camera, options, &planes);
    out.positions.push_back(g.object_points > 0 ? std::optional<Eigen::Vector3d>(g.object_centroid) : std::nullopt);
    out.objects.emplace(static_cast<int>(i), g);
  }
  return out;
}

MergeResult frame_scene(const train::Prediction& prediction, const std::vector<std::string>& categories,
                        const std::vector<std::optional<Eigen::Vector3d>>& positions, const std::vector<PropAt>& props,
                        const std::optional<KeptState>& kept, const SceneOptions& scene_options,
                        const MergeOptions& merge_options) {
  SymbolicScene scene = scene_from_prediction(prediction, categories, positions, scene_options);
  for (const auto& p : props) add_prop(scene, p.kind, p.position);
  if (!kept) return {std::move(scene), {}};
  return merge_kept_state(scene, *kept, merge_options);
}

TaskProblem task_problem(const SymbolicScene& scene, const std::string& goal_pddl, const std::string& source,
                         const std::filesystem::path& write_to) {
  TaskProblem task;
  task.goal = goal_pddl;
  task.text = problem_pddl(scene, goal_pddl);
  std::string parsed_as = source;
  if (!write_to.empty()) {
    task.domain_file = write_to / "domain.pddl";
    task.problem_file = write_to / "problem.pddl";
    write_file_atomically(task.domain_file, affordance_domain_text());
    write_file_atomically(task.problem_file, task.text);
    parsed_as = task.problem_file.string();
  }
  task.problem = pddl::parse_problem(task.text, affordance_domain(), parsed_as);
  return task;
}

PlanningResult plan_task(const TaskProblem& task, const PlannerOptions& options) {
  return plan_problem(affordance_domain(), task.problem, task.domain_file, task.problem_file, options);
}

std::unique_ptr<ArmDriver> make_driver(const std::string& mode, const ActConfig& config,
                                       const std::filesystem::path& trajectory_file) {
  if (mode == "sim") return std::make_unique<SimulatedArm>(config.arm, config.arm.ready);
  if (mode == "trajectory") return std::make_unique<TrajectoryWriter>(config.arm, trajectory_file, config.arm.ready);
  throw std::invalid_argument("execution is sim or trajectory, not '" + mode + "'");
}

PlanExecution execute_task_plan(const pddl::Plan& plan, const SymbolicScene& scene, const FrameGeometry& geometry,
                                const ActConfig& config, ArmDriver* driver) {
  return execute_plan(plan, scene, geometry.objects, config, config.arm.ready, driver);
}

std::vector<Eigen::Vector3d> tcp_path(const PlanExecution& run, const ArmModel& arm) {
  std::vector<Eigen::Vector3d> path;
  for (const auto& sample : run.trajectory().samples) path.push_back(forward_kinematics(arm, sample.q).translation());
  return path;
}

ExecutedState keep_executed_state(const SymbolicScene& scene, const TaskProblem& task, const PlanningResult& planned,
                                  const PlanExecution* run) {
  ExecutedState out;
  const pddl::Plan& plan = planned.search.plan;
  if (!run || run->ok) {
    out.steps = plan.steps.size();
    out.kept = keep_state(scene, planned.validation.final_state,
                          run ? run->moved : std::map<std::string, MovedObject>{});
    return out;
  }
  // The steps the driver completed: their effects, and where they let go of objects (a later step's release, not
  // run, must not say where an object is).
  out.whole_plan = false;
  out.steps = std::min(run->executed, plan.steps.size());
  pddl::Plan done;
  done.steps.assign(plan.steps.begin(), plan.steps.begin() + static_cast<std::ptrdiff_t>(out.steps));
  std::map<std::string, MovedObject> moved;
  for (size_t i = 0; i < out.steps && i < run->steps.size(); ++i)
    if (run->steps[i].released && !run->steps[i].step.args.empty())
      moved[run->steps[i].step.args[0]] = *run->steps[i].released;
  const pddl::Validation replayed = pddl::validate(affordance_domain(), task.problem, done);
  if (replayed.failed_step >= 0)  // the plan was validated whole: its first steps apply
    throw std::logic_error("keep_executed_state: the executed steps do not replay: " + replayed.reason);
  out.kept = keep_state(scene, replayed.final_state, moved);
  return out;
}

}  // namespace affctx::arm
