// affctx plan: a frame to a PDDL plan (and, with --execute, to arm motions), or the planner alone on PDDL files.
//   affctx plan --run R --rgb F.jpg [--depth F.png] --goal G [--detections D.json | --detector-run R2]
//               [--state S.json] [--peg|--string|--beans x,y,z] [--planner builtin|fast-downward|auto]
//               [--search astar|greedy|...] [--execute sim|trajectory] [--arm A.yaml] [--out DIR]
//   affctx plan --domain D.pddl --problem P.pddl [--planner ...] [--search ...] [--out plan.txt]
// Frame mode: inference, then planning/pipeline.h's steps: the association with a class-aware detector, each
// detection's geometry, the kept state merged in, the problem, the plan (validated), its execution, the state kept
// after what was executed; writes DIR/domain.pddl, problem.pddl, plan.txt, state.json (and --state S.json),
// plan.json, plan.png, inference/, and with --execute trajectory.jsonl.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <unistd.h>

#include <opencv2/imgproc.hpp>

#include "apps/arm_frame.h"
#include "apps/command.h"
#include "core/atomic_file.h"
#include "eval/prediction_io.h"
#include "planning/pipeline.h"

namespace affctx::apps {
namespace {

namespace fs = std::filesystem;

struct PlanArgs {
  // model and frame
  std::string run, weights, config, inference, arm_config, out;
  ArmFrameArgs frame;
  std::vector<std::string> set;
  // symbolic
  std::string goal, detections, detector_run, state;
  std::vector<std::string> pegs, strings, beans;
  double match_iou = 0.5, match_size_ratio = 2.0, match_distance = 0.05;
  int min_pixels = -1;  // -1: the arm config's act.min_pixels
  // planner
  std::string domain, problem, planner = "builtin", search = "astar", execute;
  double max_seconds = 60;
};

arm::PlannerOptions planner_options(const PlanArgs& args, const fs::path& work_dir) {
  arm::PlannerOptions o;
  o.kind = arm::parse_planner(args.planner);
  o.search.algorithm = pddl::parse_algorithm(args.search);
  o.search.max_seconds = args.max_seconds;
  o.optimal = pddl::is_optimal(o.search.algorithm);
  o.work_dir = work_dir;
  return o;
}

void print_result(const arm::PlanningResult& r) {
  std::cout << r.search.planner << ": " << pddl::status_name(r.search.status);
  if (r.ground_actions) std::cout << ", " << r.ground_facts << " facts, " << r.ground_actions << " ground actions";
  std::cout << ", " << r.search.expanded << " expanded, " << r.search.seconds * 1000 << " ms\n";
  if (r.search.status != pddl::SearchStatus::kSolved) {
    std::cout << (r.search.status == pddl::SearchStatus::kUnsolvable ? "unsolvable" : "no plan (search limit)")
              << (r.search.message.empty() ? "" : ": " + r.search.message) << "\n";
    return;
  }
  for (const auto& step : r.search.plan.steps) std::cout << "  " << step.text() << "\n";
  std::cout << "cost " << r.search.plan.cost() << " (validated)\n";
}

// Planner alone on PDDL files.
void run_files(const PlanArgs& args) {
  const pddl::Domain domain = pddl::read_domain(args.domain);
  const pddl::Problem problem = pddl::read_problem(args.problem, domain);
  // Fast Downward's own files (output.sas, sas_plan) go to a folder of their own, removed afterwards.
  const fs::path work = fs::temp_directory_path() / ("affctx-plan-" + std::to_string(getpid()));
  fs::create_directories(work);
  arm::PlanningResult r;
  try {
    r = arm::plan_problem(domain, problem, args.domain, args.problem, planner_options(args, work));
  } catch (...) {
    fs::remove_all(work);
    throw;
  }
  fs::remove_all(work);
  print_result(r);
  if (r.search.status == pddl::SearchStatus::kUnsolvable) throw std::runtime_error("plan: the problem is unsolvable");
  if (r.search.status != pddl::SearchStatus::kSolved)
    throw std::runtime_error("plan: no plan within the search limit (--max-seconds)");
  if (!args.out.empty()) {
    write_file_atomically(args.out, pddl::to_ipc(r.search.plan));
    std::cout << "plan -> " << args.out << "\n";
  }
}

cv::Mat render_plan(const cv::Mat& bgr, const train::Prediction& prediction, const arm::SymbolicScene& scene,
                    const std::vector<std::string>& lines, const arm::Camera& camera,
                    const std::vector<Eigen::Vector3d>& tcp_path) {
  cv::Mat image = eval::render_prediction(bgr, prediction);
  for (const auto& o : scene.objects) {
    if (o.detection < 0 || o.detection >= static_cast<int>(prediction.objects.size())) continue;
    const Box& b = prediction.objects[o.detection].box;
    cv::putText(image, o.name, {static_cast<int>(b[0]), std::max(12, static_cast<int>(b[3]) + 14)},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, {255, 255, 255}, 1, cv::LINE_AA);
  }
  std::vector<cv::Point> path;
  const arm::Camera at_size = camera.resized(bgr.cols, bgr.rows);
  for (const auto& p : tcp_path)
    if (auto uv = at_size.project_from_base(p)) path.emplace_back(static_cast<int>(uv->x()), static_cast<int>(uv->y()));
  if (path.size() >= 2) cv::polylines(image, path, false, {0, 255, 255}, 1, cv::LINE_AA);
  int y = 16;
  for (const auto& line : lines) {
    cv::putText(image, line, {6, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 3, cv::LINE_AA);
    cv::putText(image, line, {6, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {255, 255, 255}, 1, cv::LINE_AA);
    y += 16;
  }
  return image;
}

// The class-aware detector's boxes on the frame: --detections, or --detector-run run on it; none without either.
std::optional<std::vector<arm::ClassDetection>> class_boxes(const PlanArgs& args, const ArmFrame& frame) {
  if (args.detections.empty() && args.detector_run.empty()) return std::nullopt;
  if (!args.detections.empty() && !args.detector_run.empty())
    throw std::invalid_argument("plan: give --detections or --detector-run, not both");
  if (!args.detections.empty()) return arm::read_class_detections(args.detections);
  const train::Predictor detector = arm::load_class_detector(args.detector_run, "plan: --detector-run");
  return arm::class_detections(detector.predict(frame.image.bgr, frame.image.depth, frame.rgb));
}

// --peg, --string, --beans, in that order.
std::vector<arm::PropAt> props(const PlanArgs& args) {
  std::vector<arm::PropAt> out;
  for (const auto& p : args.pegs) out.push_back({"peg", parse_point(p, "--peg")});
  for (const auto& p : args.strings) out.push_back({"string", parse_point(p, "--string")});
  for (const auto& p : args.beans) out.push_back({"beans", parse_point(p, "--beans")});
  return out;
}

// plan.json without the execution: the goal, the planner, its statistics, the plan.
nlohmann::json plan_summary(const std::string& goal, const arm::PlanningResult& r) {
  nlohmann::json summary;
  summary["format"] = "affctx-plan-1";
  summary["goal"] = goal;
  summary["planner"] = r.search.planner;
  summary["status"] = pddl::status_name(r.search.status);
  summary["search_ms"] = r.search.seconds * 1000;
  summary["expanded"] = r.search.expanded;
  summary["plan"] = nlohmann::json::array();
  return summary;
}

// plan.json's "execution": each step's outcome.
nlohmann::json execution_summary(const arm::PlanExecution& run, const std::string& mode) {
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : run.steps)
    steps.push_back({{"step", s.step.text()}, {"ok", s.ok}, {"stage", s.stage}, {"message", s.message},
                     {"waypoints", s.primitive.waypoints.size()}, {"samples", s.path.trajectory.samples.size()}});
  return {{"mode", mode}, {"ok", run.ok}, {"message", run.message}, {"steps", steps}};
}

// The scene from the frame's detections: named by the class boxes, placed by the geometry, the props added and
// the kept state (--state, when it exists) merged in. Prints what the association and the state keeper decided.
arm::SymbolicScene frame_symbolic_scene(const PlanArgs& args, const ArmFrame& frame, const train::Prediction& prediction,
                               const arm::FrameGeometry& geometry, const arm::ActConfig& config) {
  std::vector<std::string> categories;
  if (const auto classes = class_boxes(args, frame)) {
    const arm::DetectionNames names =
        arm::name_detections(prediction, *classes, {args.match_iou, args.match_size_ratio, 0.5});
    for (const auto& line : names.report) std::cout << "association: " << line << "\n";
    categories = names.categories;
  }
  arm::SceneOptions scene_options;
  scene_options.min_pixels = args.min_pixels >= 0 ? args.min_pixels : config.act.min_pixels;
  const std::vector<arm::PropAt> task_props = props(args);
  std::optional<arm::KeptState> kept;
  if (!args.state.empty() && fs::exists(args.state)) kept = arm::load_kept_state(args.state);
  arm::MergeOptions merge;
  merge.match_distance = args.match_distance;
  arm::MergeResult merged =
      arm::frame_scene(prediction, categories, geometry.positions, task_props, kept, scene_options, merge);
  for (const auto& line : merged.report) std::cout << "state keeper: " << line << "\n";
  return std::move(merged.scene);
}

void run_frame(const PlanArgs& args) {
  if (args.goal.empty()) throw std::invalid_argument("plan: --goal is required with a frame (e.g. --goal \"in knife bowl\")");
  if (!args.execute.empty() && args.execute != "sim" && args.execute != "trajectory")
    throw std::invalid_argument("plan: --execute is sim or trajectory, not '" + args.execute + "'");
  const fs::path out = args.out.empty() ? fs::path("plan") : fs::path(args.out);
  const arm::ActConfig config = args.arm_config.empty() ? arm::ActConfig{} : arm::load_act_config(args.arm_config);
  const std::string config_name = args.arm_config.empty() ? std::string("the built-in arm config") : args.arm_config;
  const ArmFrame frame = load_arm_frame(args.frame, config, config_name, "plan");
  std::string weights;
  const train::Prediction prediction =
      predict_frame({args.run, args.config, args.weights}, args.inference, args.set, frame, "plan", &weights);
  fs::create_directories(out);
  eval::write_prediction(out / "inference", prediction, frame.image.bgr, {frame.rgb, frame.depth, weights}, false);

  // Geometry of every detection: positions for the state keeper, targets for execution.
  const arm::FrameGeometry geometry =
      arm::frame_geometry(prediction, frame.image.depth, frame.camera, config.act.geometry);
  const arm::SymbolicScene scene = frame_symbolic_scene(args, frame, prediction, geometry, config);

  const arm::TaskProblem task = arm::task_problem(scene, arm::goal_to_pddl(args.goal, scene), "", out);
  std::cout << "objects:";
  for (const auto& o : scene.objects) std::cout << " " << o.name << (o.detection < 0 ? " (kept)" : "");
  std::cout << "\ngoal: " << task.goal << "\n";

  const arm::PlanningResult r = arm::plan_task(task, planner_options(args, out));
  print_result(r);
  nlohmann::json summary = plan_summary(task.goal, r);
  std::vector<std::string> lines{"goal: " + args.goal};
  if (r.search.status != pddl::SearchStatus::kSolved) {
    lines.push_back(pddl::status_name(r.search.status));
    write_file_atomically(out / "plan.json", summary.dump(1) + "\n");
    datasets::write_image_atomically(out / "plan.png", render_plan(frame.image.bgr, prediction, scene, lines,
                                                                   frame.camera, {}));
    throw std::runtime_error("plan: " + std::string(r.search.status == pddl::SearchStatus::kUnsolvable
                                                        ? "the goal is unsolvable from this state"
                                                        : "no plan within the search limit") +
                             (r.search.message.empty() ? "" : ": " + r.search.message) + " (see " +
                             (out / "problem.pddl").string() + ")");
  }
  write_file_atomically(out / "plan.txt", pddl::to_ipc(r.search.plan));
  for (const auto& step : r.search.plan.steps) {
    summary["plan"].push_back(step.text());
    lines.push_back(step.text());
  }

  // Execution through the primitives.
  std::optional<arm::PlanExecution> run;
  if (!args.execute.empty()) {
    const std::unique_ptr<arm::ArmDriver> driver = arm::make_driver(args.execute, config, out / "trajectory.jsonl");
    run = arm::execute_task_plan(r.search.plan, scene, geometry, config, driver.get());
    summary["execution"] = execution_summary(*run, args.execute);
    std::cout << "execute (" << args.execute << "): " << (run->ok ? "all " + std::to_string(run->steps.size()) + " steps done"
                                                                   : run->message) << "\n";
  }
  datasets::write_image_atomically(out / "plan.png", render_plan(frame.image.bgr, prediction, scene, lines, frame.camera,
                                                                 run ? arm::tcp_path(*run, config.arm)
                                                                     : std::vector<Eigen::Vector3d>{}));

  // The kept state: what was executed (the plan's terminal facts when it all ran, or none was asked to run);
  // positions from execution where it ran.
  const arm::ExecutedState kept = arm::keep_executed_state(scene, task, r, run ? &*run : nullptr);
  if (!kept.whole_plan && kept.steps == 0)
    std::cout << "state keeper: execution stopped before its first step: keeping the state before the plan, not "
                 "the plan's end\n";
  else if (!kept.whole_plan)
    std::cout << "state keeper: execution stopped after " << kept.steps << " of " << r.search.plan.steps.size()
              << " steps: keeping the state after step " << kept.steps << " "
              << r.search.plan.steps[kept.steps - 1].text() << ", not the plan's end\n";
  arm::save_kept_state(out / "state.json", kept.kept);
  if (!args.state.empty()) arm::save_kept_state(args.state, kept.kept);
  write_file_atomically(out / "plan.json", summary.dump(1) + "\n");
  std::cout << "plan -> " << (out / "plan.txt").string() << ", state -> "
            << (args.state.empty() ? (out / "state.json").string() : args.state) << "\n";
  if (run && !run->message.empty()) throw std::runtime_error("plan: execution stopped: " + run->message);
}

Registration plan_command("plan", "Detections to a PDDL plan (and arm motions), or the planner alone on PDDL files",
                          [](CLI::App& sub) {
  auto args = std::make_shared<PlanArgs>();
  sub.add_option("--run", args->run, "training run folder (the affordance detector)");
  sub.add_option("--weights", args->weights, "weights file (with --config)");
  sub.add_option("--config", args->config, "experiment config (with --weights)");
  sub.add_option("--inference", args->inference, "an `affctx infer` folder instead of a model");
  sub.add_option("--rgb", args->frame.rgb, "colour image");
  sub.add_option("--depth", args->frame.depth, "its depth map (default: <stem>_depth.png beside it)");
  sub.add_option("--scene", args->frame.scene, "a scene JSON for the camera (default: <stem>_scene.json beside it)");
  sub.add_flag("--no-scene", args->frame.no_scene, "take the camera from --arm even when a scene JSON is beside it");
  sub.add_option("--arm", args->arm_config, "arm, camera and act config (default: built in)");
  sub.add_option("--set", args->set, "override a key of the run's config (repeatable)");
  sub.add_option("--goal", args->goal, "in X C | on X S | held X | on-table X | pound P [T] | cut S [T] | scoop B [T], "
                                       "joined by ',' or 'and'; ?x for any object; or a PDDL goal \"(...)\"");
  sub.add_option("--detections", args->detections, "a class-aware detector's boxes, JSON [{class, box, score}]");
  sub.add_option("--detector-run", args->detector_run, "a class-aware run (model.detector: classes) to run on the frame");
  sub.add_option("--match-iou", args->match_iou, "association: minimum IoU")->capture_default_str();
  sub.add_option("--match-size-ratio", args->match_size_ratio, "association: largest area ratio")->capture_default_str();
  sub.add_option("--min-pixels", args->min_pixels, "pixels of an affordance inside a box for it to be present (default: "
                                                   "the arm config's act.min_pixels, 50)");
  sub.add_option("--state", args->state, "the kept state: merged in when it exists, written after the plan");
  sub.add_option("--match-distance", args->match_distance, "state keeper: metres within which a detection is a kept "
                                                           "object")->capture_default_str();
  sub.add_option("--peg", args->pegs, "a peg at x,y,z (base frame, m; repeatable)");
  sub.add_option("--string", args->strings, "a string at x,y,z (repeatable)");
  sub.add_option("--beans", args->beans, "beans at x,y,z (repeatable)");
  sub.add_option("--domain", args->domain, "planner alone: a domain file (with --problem)");
  sub.add_option("--problem", args->problem, "planner alone: a problem file");
  sub.add_option("--planner", args->planner, "builtin | fast-downward | auto (Fast Downward when on PATH)")
      ->capture_default_str();
  sub.add_option("--search", args->search, "built-in search: astar (h_max, optimal) | astar-blind | greedy (h_FF) | "
                                           "greedy-add; Fast Downward: astar(blind()) when optimal, else lama-first")
      ->capture_default_str();
  sub.add_option("--max-seconds", args->max_seconds, "built-in search time limit")->capture_default_str();
  sub.add_option("--execute", args->execute, "sim (the simulated arm) | trajectory (write trajectory.jsonl)");
  sub.add_option("--out", args->out, "output folder (frame mode, default plan/) or plan file (planner alone)");
  sub.callback([args] {
    const bool files = !args->domain.empty() || !args->problem.empty();
    if (files) {
      if (args->domain.empty() || args->problem.empty())
        throw std::invalid_argument("plan: the planner alone needs both --domain and --problem");
      if (!args->frame.rgb.empty()) throw std::invalid_argument("plan: give a frame (--rgb) or PDDL files, not both");
      run_files(*args);
    } else {
      if (args->frame.rgb.empty()) throw std::invalid_argument("plan: give --rgb F.jpg (a frame) or --domain and --problem");
      run_frame(*args);
    }
  });
});

}  // namespace
}  // namespace affctx::apps
