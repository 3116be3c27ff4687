// affctx act --run R --rgb F.jpg [--depth F.png] --do grasp|contain|support|pound|cut|scoop [--target x,y,z]
//            [--destination x,y,z] [--arm configs/arm/panda.yaml] [--scene F_scene.json] [--out DIR]
// One frame through the whole chain (robot/act.h): inference, geometry, the primitive, IK along its Cartesian path,
// the simulated arm running it. Writes DIR/trajectory.jsonl (for a real driver), DIR/act.png, DIR/act.json and the
// inference's files; exits non-zero when the frame has no suitable detection or the motion cannot be planned.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "apps/arm_frame.h"
#include "apps/command.h"
#include "robot/act.h"
#include "robot/driver.h"
#include "core/atomic_file.h"
#include "datasets/frame_io.h"
#include "datasets/umd_format.h"
#include "eval/prediction_io.h"
#include "model/predictor.h"

namespace affctx::apps {
namespace {

namespace fs = std::filesystem;

struct ActArgs {
  std::string run, weights, config, inference, rgb, depth, task, target, destination, scene, out = "act";
  std::string arm_config;  // empty: the built-in defaults (configs/arm/panda.yaml spells them out)
  bool no_scene = false;
  std::vector<std::string> set;
};

void run_act(const ActArgs& args) {
  arm::ActRequest request;
  request.task = arm::parse_task(args.task);
  if (!args.target.empty()) request.target = parse_point(args.target, "--target");
  if (!args.destination.empty()) request.destination = parse_point(args.destination, "--destination");
  if (arm::task_needs_target(request.task) && !request.target)
    throw std::invalid_argument(std::string("act: --do ") + args.task + " needs --target x,y,z (base frame, metres)");
  const arm::ActConfig config = args.arm_config.empty() ? arm::ActConfig{} : arm::load_act_config(args.arm_config);
  const std::string config_name = args.arm_config.empty() ? std::string("the built-in arm config") : args.arm_config;
  const ArmFrame frame = load_arm_frame({args.rgb, args.depth, args.scene, args.no_scene}, config, config_name, "act");
  const datasets::RgbdImage& image = frame.image;
  const arm::Camera& camera = frame.camera;

  std::string weights;
  const train::Prediction prediction =
      predict_frame({args.run, args.config, args.weights}, args.inference, args.set, frame, "act", &weights);
  const auto t0 = std::chrono::steady_clock::now();
  const arm::ActOutcome outcome =
      arm::act_on_frame(prediction, image.depth, camera, request, config, config.arm.ready);

  // Execute on the simulated arm (it refuses limit and velocity violations), and write the trajectory for a real one.
  arm::ExecutionResult executed;
  if (outcome.ok) {
    const arm::GripperState gripper = outcome.primitive.gripper_at_start;
    arm::SimulatedArm sim(config.arm, config.arm.ready, gripper);
    executed = sim.execute(outcome.path.trajectory);
    if (executed.ok) {
      arm::TrajectoryWriter writer(config.arm, fs::path(args.out) / "trajectory.jsonl", config.arm.ready, gripper);
      const arm::ExecutionResult written = writer.execute(outcome.path.trajectory);
      if (!written.ok) throw std::runtime_error("act: writing the trajectory: " + written.error);
    }
  }
  // The frame's time: its inference, then the chain (not loading the model).
  const double seconds = prediction.seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  fs::create_directories(args.out);
  eval::write_prediction(fs::path(args.out) / "inference", prediction, image.bgr,
                         {args.rgb, frame.depth, weights}, false);
  nlohmann::json summary = arm::outcome_to_json(outcome, prediction, request);
  summary["camera_source"] = frame.camera_source;
  if (outcome.ok) summary["execution"] = {{"ok", executed.ok}, {"error", executed.error}};
  summary["timing"]["total_s"] = seconds;
  write_file_atomically(fs::path(args.out) / "act.json", summary.dump(1) + "\n");
  datasets::write_image_atomically(fs::path(args.out) / "act.png", arm::render_act(image.bgr, prediction, outcome, camera));

  for (size_t i = 0; i < prediction.objects.size(); ++i)
    std::cout << "  " << eval::describe_object(prediction.objects[i], static_cast<int>(i + 1)) << "\n";
  if (!outcome.ok)
    throw std::runtime_error("act: " + args.task + " stopped at " + outcome.stage + ": " + outcome.message +
                             " (see " + (fs::path(args.out) / "act.png").string() + ")");
  if (!executed.ok) throw std::runtime_error("act: the simulated arm refused the trajectory: " + executed.error);
  std::cout << "act: " << outcome.primitive.name << " on detection #" << outcome.object + 1 << ": "
            << outcome.primitive.waypoints.size() << " waypoints, " << outcome.path.trajectory.samples.size()
            << " samples, " << outcome.path.trajectory.duration() << " s of motion; " << seconds
            << " s for the frame (inference " << prediction.seconds << " s) -> " << args.out << "\n";
}

Registration act_command("act", "One RGB-D frame to an arm motion: infer, geometry, primitive, IK, trajectory",
                         [](CLI::App& sub) {
  auto args = std::make_shared<ActArgs>();
  sub.add_option("--run", args->run, "training run folder");
  sub.add_option("--weights", args->weights, "weights file (with --config)");
  sub.add_option("--config", args->config, "experiment config (with --weights)");
  sub.add_option("--inference", args->inference, "act on a prediction made before: an `affctx infer` folder "
                                                 "(detections.json, label.png)");
  sub.add_option("--rgb", args->rgb, "colour image")->required();
  sub.add_option("--depth", args->depth, "its depth map, 16-bit PNG in mm (default: <stem>_depth.png beside it)");
  sub.add_option("--do", args->task, "grasp | wrap-grasp | contain | support | pound | cut | scoop")
      ->required()
      ->check(CLI::IsMember({"grasp", "wrap-grasp", "contain", "support", "pound", "cut", "scoop"}));
  sub.add_option("--target", args->target, "x,y,z in the base frame (m): pound's peg, cut's string, scoop's beans");
  sub.add_option("--destination", args->destination, "scoop: where the beans go (default: 15 cm beside --target in y)");
  sub.add_option("--arm", args->arm_config, "arm, camera and act config (default: built in, as configs/arm/panda.yaml)");
  sub.add_option("--scene", args->scene, "a scene JSON for the camera (default: <stem>_scene.json beside the frame)");
  sub.add_flag("--no-scene", args->no_scene, "take the camera from --arm even when a scene JSON is beside the frame");
  sub.add_option("--out", args->out, "output folder")->capture_default_str();
  sub.add_option("--set", args->set, "override a key of the run's config (repeatable)");
  sub.callback([args] { run_act(*args); });
});

}  // namespace
}  // namespace affctx::apps
