// planning/pipeline on a hand-made frame: a knife (a handle and a blade) and a bowl (its contain region) as flat
// plates above a table, ray-cast from straight above into a label map and a depth map; the detections are the
// objects' boxes. Each step's outcome is checked: the names, the positions, the scene with props and a kept state,
// the problem files, the plan, its execution on the simulated arm, and the state kept when execution stops.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "planning/pipeline.h"

namespace affctx::arm {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;

// A flat top face at `height` (base z): a bar (length along x, width along y) or a disc.
struct Plate {
  Vector2d centre;
  double length, width;  // a disc: length = diameter
  double height;
  int label;
  bool disc = false;
  bool contains(const Vector2d& p) const {
    const Vector2d d = p - centre;
    if (disc) return d.norm() <= length / 2;
    return std::abs(d.x()) <= length / 2 && std::abs(d.y()) <= width / 2;
  }
};

const Plate kHandle{{0.45, 0.12}, 0.10, 0.02, 0.02, affctx::kGrasp};
const Plate kBlade{{0.565, 0.12}, 0.12, 0.025, 0.01, affctx::kCut};
const Plate kBowl{{0.5, -0.15}, 0.12, 0, 0.06, affctx::kContain, true};

struct Frame {
  Camera camera;
  cv::Mat label, depth;
  train::Prediction prediction;  // the knife's detection, then the bowl's
};

Box box_of(const cv::Mat& mask) {
  const cv::Rect r = cv::boundingRect(mask);
  return {static_cast<float>(r.x - 4), static_cast<float>(r.y - 4), static_cast<float>(r.x + r.width + 3),
          static_cast<float>(r.y + r.height + 3)};
}

// Straight down from 0.8 m above (0.5, 0, 0): each pixel's ray meets the nearest plate or the table (z = 0).
Frame render() {
  Frame f;
  f.camera.base_from_camera = look_at(Vector3d(0.5, 0, 0.8), Vector3d(0.5, 0, 0), Vector3d::UnitX());
  const int w = f.camera.intrinsics.width, h = f.camera.intrinsics.height;
  f.label = cv::Mat::zeros(h, w, CV_8U);
  f.depth = cv::Mat::zeros(h, w, CV_16U);
  const Vector3d eye = f.camera.base_from_camera.translation();
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const Vector3d ray = f.camera.base_from_camera.linear() * f.camera.back_project(u, v, 1000);
      double best = -eye.z() / ray.z();
      int label = 0;
      for (const Plate& p : {kHandle, kBlade, kBowl}) {
        const double t = (p.height - eye.z()) / ray.z();
        if (t > 0 && t < best && p.contains((eye + t * ray).head<2>())) best = t, label = p.label;
      }
      f.depth.at<uint16_t>(v, u) = static_cast<uint16_t>(std::lround(best * 1000));
      f.label.at<uint8_t>(v, u) = static_cast<uint8_t>(label);
    }
  f.prediction.label = f.label;
  for (const cv::Mat& mask : {cv::Mat((f.label == affctx::kGrasp) | (f.label == affctx::kCut)),
                             cv::Mat(f.label == affctx::kContain)}) {
    train::PredictedObject o;
    o.box = box_of(mask);
    o.objectness = 1;
    train::count_affordances(f.label, {}, o);
    f.prediction.objects.push_back(o);
  }
  return f;
}

const Frame& frame() {
  static const Frame f = render();
  return f;
}

std::vector<ClassDetection> class_boxes() {
  const auto& objects = frame().prediction.objects;
  return {{"knife", objects[0].box, 0.9f}, {"bowl", objects[1].box, 0.8f}, {"cup", {5, 5, 40, 40}, 0.7f}};
}

// The frame's scene: named, placed, with no props and no kept state.
SymbolicScene seen_scene() {
  const FrameGeometry g = frame_geometry(frame().prediction, frame().depth, frame().camera);
  return frame_scene(frame().prediction, name_detections(frame().prediction, class_boxes()).categories, g.positions,
                     {}, std::nullopt)
      .scene;
}

std::vector<std::string> relations(const KeptState& kept) {
  std::vector<std::string> out;
  for (const auto& r : kept.relations) out.push_back(r.text());
  return out;
}

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("affctx_pipeline_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  return dir;
}

TEST(Pipeline, NamesTheDetectionsByTheirClassBoxes) {
  const auto& prediction = frame().prediction;
  ASSERT_EQ(prediction.objects.size(), 2u);
  const DetectionNames names = name_detections(prediction, class_boxes());
  EXPECT_EQ(names.categories, (std::vector<std::string>{"knife", "bowl"}));
  EXPECT_EQ(names.report, (std::vector<std::string>{"class box 3 (cup, score 0.7) matches no affordance detection"}));
  // Without the knife's box, the knife's detection is left over and says so; a higher IoU bar is printed as given.
  const DetectionNames partial = name_detections(prediction, {class_boxes()[1]}, {0.6, 2.0, 0.5});
  EXPECT_EQ(partial.categories, (std::vector<std::string>{"", "bowl"}));
  EXPECT_EQ(partial.report, (std::vector<std::string>{"detection #1 has no class box (IoU >= 0.6)"}));
}

TEST(Pipeline, GeometryPlacesEveryDetection) {
  const FrameGeometry g = frame_geometry(frame().prediction, frame().depth, frame().camera);
  ASSERT_EQ(g.positions.size(), 2u);
  ASSERT_EQ(g.objects.size(), 2u);
  ASSERT_TRUE(g.positions[0] && g.positions[1]);
  // The knife's centroid lies between its handle and its blade (the blade has more pixels), the bowl's at its centre.
  EXPECT_GT(g.positions[0]->x(), kHandle.centre.x());
  EXPECT_LT(g.positions[0]->x(), kBlade.centre.x());
  EXPECT_NEAR(g.positions[0]->y(), 0.12, 0.005);
  EXPECT_NEAR(g.positions[1]->x(), 0.5, 0.005);
  EXPECT_NEAR(g.positions[1]->y(), -0.15, 0.005);
  EXPECT_NEAR(g.positions[1]->z(), 0.06, 0.005);
  // The support under each is the table, found once for the frame.
  for (const auto& [i, object] : g.objects) {
    EXPECT_TRUE(object.table.found) << i;
    EXPECT_NEAR(object.table.height(*g.positions[static_cast<size_t>(i)]), g.positions[static_cast<size_t>(i)]->z(), 0.005);
  }
  EXPECT_TRUE(g.objects.at(0)[affctx::kGrasp].ok());
  EXPECT_TRUE(g.objects.at(1)[affctx::kContain].ok());
  // No detections: nothing to place.
  train::Prediction empty;
  empty.label = frame().label;
  EXPECT_TRUE(frame_geometry(empty, frame().depth, frame().camera).positions.empty());
}

TEST(Pipeline, SceneFromTheDetectionsThePropsAndTheKeptState) {
  const FrameGeometry g = frame_geometry(frame().prediction, frame().depth, frame().camera);
  const std::vector<std::string> categories = name_detections(frame().prediction, class_boxes()).categories;
  const MergeResult fresh =
      frame_scene(frame().prediction, categories, g.positions, {{"peg", {0.4, 0, 0.02}}, {"peg", {0.4, 0.1, 0.02}}},
                  std::nullopt);
  EXPECT_TRUE(fresh.report.empty());
  ASSERT_EQ(fresh.scene.objects.size(), 2u);
  EXPECT_EQ(fresh.scene.objects[0].name, "knife");
  EXPECT_TRUE(fresh.scene.objects[0].has(affctx::kGrasp) && fresh.scene.objects[0].has(affctx::kCut));
  EXPECT_EQ(fresh.scene.objects[1].name, "bowl");
  EXPECT_TRUE(fresh.scene.objects[1].has(affctx::kContain));
  ASSERT_EQ(fresh.scene.props.size(), 2u);
  EXPECT_EQ(fresh.scene.props[1].name, "peg-2");

  // A kept spoon in the bowl that this frame does not show stays, with its relation.
  KeptState kept;
  SceneObject spoon;
  spoon.name = spoon.category = "spoon";
  spoon.affordances[affctx::kGrasp - 1] = true;
  spoon.position = Vector3d(0.5, -0.15, 0.05);
  kept.objects = {spoon, fresh.scene.objects[1]};
  kept.objects[1].detection = -1;
  kept.relations = {{"in", {"spoon", "bowl"}}};
  const MergeResult merged = frame_scene(frame().prediction, categories, g.positions, {}, kept);
  ASSERT_NE(merged.scene.find("spoon"), nullptr);
  EXPECT_EQ(merged.scene.find("spoon")->detection, -1);
  EXPECT_EQ(merged.scene.find("bowl")->detection, 1) << "the kept bowl is the one seen";
  EXPECT_EQ(merged.scene.relations.size(), 1u);
  const bool reported = std::any_of(merged.report.begin(), merged.report.end(), [](const std::string& line) {
    return line.find("'spoon' is not in view") != std::string::npos;
  });
  EXPECT_TRUE(reported);
}

TEST(Pipeline, ProblemFilesAndPlan) {
  const SymbolicScene scene = seen_scene();
  const fs::path dir = temp_dir("problem");
  fs::create_directories(dir);
  const TaskProblem task = task_problem(scene, goal_to_pddl("in knife bowl", scene), "unused", dir);
  EXPECT_EQ(task.goal, "(in knife bowl)");
  EXPECT_EQ(task.problem_file, dir / "problem.pddl");
  std::ifstream in(task.problem_file);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()), task.text);
  EXPECT_TRUE(fs::exists(dir / "domain.pddl"));
  const PlanningResult r = plan_task(task, {});
  ASSERT_EQ(r.search.status, pddl::SearchStatus::kSolved);
  ASSERT_EQ(r.search.plan.steps.size(), 2u);
  EXPECT_EQ(r.search.plan.steps[0].text(), "(pick knife)");
  EXPECT_EQ(r.search.plan.steps[1].text(), "(place-in knife bowl)");
  // Without a folder nothing is written; a goal that does not parse still leaves its problem for inspection.
  EXPECT_TRUE(task_problem(scene, task.goal, "frame").problem_file.empty());
  fs::remove(dir / "problem.pddl");
  EXPECT_THROW(task_problem(scene, "(no-such-predicate knife)", "frame", dir), pddl::ParseError);
  EXPECT_TRUE(fs::exists(dir / "problem.pddl"));
  fs::remove_all(dir);
}

// A driver that runs the first `steps` trajectories on a simulated arm and refuses the next.
class StopsAfter final : public ArmDriver {
 public:
  StopsAfter(const ActConfig& config, size_t steps) : arm_(config.arm, config.arm.ready), steps_(steps) {}
  ExecutionResult execute(const JointTrajectory& trajectory) override {
    if (calls_++ == steps_) return {false, "the test stops the arm here", -1, -1};
    return arm_.execute(trajectory);
  }
  Eigen::VectorXd current_joints() const override { return arm_.current_joints(); }
  GripperState gripper() const override { return arm_.gripper(); }

 private:
  SimulatedArm arm_;
  size_t steps_, calls_ = 0;
};

struct Executed {
  SymbolicScene scene;
  TaskProblem task;
  PlanningResult planned;
  PlanExecution run;
};

Executed knife_into_bowl(ArmDriver* driver) {
  Executed e;
  e.scene = seen_scene();
  e.task = task_problem(e.scene, "(in knife bowl)", "frame");
  e.planned = plan_task(e.task, {});
  const FrameGeometry g = frame_geometry(frame().prediction, frame().depth, frame().camera);
  e.run = execute_task_plan(e.planned.search.plan, e.scene, g, ActConfig{}, driver);
  return e;
}

TEST(Pipeline, ExecutesThePlanAndKeepsItsEnd) {
  const ActConfig config;
  const auto driver = make_driver("sim", config, "");
  ASSERT_NE(dynamic_cast<SimulatedArm*>(driver.get()), nullptr);
  EXPECT_THROW(make_driver("real", config, ""), std::invalid_argument);
  const Executed e = knife_into_bowl(driver.get());
  ASSERT_TRUE(e.run.ok) << e.run.message;
  EXPECT_EQ(e.run.executed, 2u);
  EXPECT_GT(tcp_path(e.run, config.arm).size(), 10u);
  const ExecutedState kept = keep_executed_state(e.scene, e.task, e.planned, &e.run);
  EXPECT_TRUE(kept.whole_plan);
  EXPECT_EQ(kept.steps, 2u);
  EXPECT_EQ(relations(kept.kept), (std::vector<std::string>{"(in knife bowl)"}));
  // The knife is where the arm let go of it, over the bowl.
  ASSERT_TRUE(kept.kept.objects[0].position);
  EXPECT_NEAR(kept.kept.objects[0].position->x(), 0.5, 0.03);
  EXPECT_NEAR(kept.kept.objects[0].position->y(), -0.15, 0.03);
  EXPECT_TRUE(kept.kept.objects[0].kept_grasp.has_value());
  // Planned but not run: the plan's end, the positions as seen.
  const ExecutedState planned_only = keep_executed_state(e.scene, e.task, e.planned, nullptr);
  EXPECT_EQ(relations(planned_only.kept), (std::vector<std::string>{"(in knife bowl)"}));
  EXPECT_EQ(*planned_only.kept.objects[0].position, *e.scene.objects[0].position);
}

// The state keeper records what was executed: an arm that stops after the pick holds the knife, it has not put it
// into the bowl; one that stops before anything leaves the scene as it was.
TEST(Pipeline, KeptStateIsWhatWasExecuted) {
  StopsAfter after_pick(ActConfig{}, 1);
  const Executed e = knife_into_bowl(&after_pick);
  ASSERT_FALSE(e.run.ok);
  EXPECT_EQ(e.run.failed_step, 1);
  EXPECT_EQ(e.run.executed, 1u);
  const ExecutedState kept = keep_executed_state(e.scene, e.task, e.planned, &e.run);
  EXPECT_FALSE(kept.whole_plan);
  EXPECT_EQ(kept.steps, 1u);
  EXPECT_EQ(relations(kept.kept), (std::vector<std::string>{"(held knife)"}));
  EXPECT_EQ(*kept.kept.objects[0].position, *e.scene.objects[0].position) << "not let go of over the bowl";
  EXPECT_FALSE(kept.kept.objects[0].kept_grasp.has_value());

  StopsAfter at_once(ActConfig{}, 0);
  const Executed none = knife_into_bowl(&at_once);
  EXPECT_EQ(none.run.executed, 0u);
  const ExecutedState unchanged = keep_executed_state(none.scene, none.task, none.planned, &none.run);
  EXPECT_EQ(unchanged.steps, 0u);
  EXPECT_TRUE(relations(unchanged.kept).empty());
}

}  // namespace
}  // namespace affctx::arm
