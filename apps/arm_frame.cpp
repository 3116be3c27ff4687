#include "apps/arm_frame.h"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/json_file.h"
#include "eval/prediction_io.h"

namespace affctx::apps {

namespace fs = std::filesystem;

ArmFrame load_arm_frame(const ArmFrameArgs& args, const arm::ActConfig& config, const std::string& config_name,
                        const std::string& command) {
  ArmFrame frame;
  frame.rgb = args.rgb;
  frame.depth = args.depth.empty() ? datasets::beside_rgb(args.rgb, "_depth.png") : args.depth;
  if (frame.depth.empty())
    throw std::invalid_argument(command + ": --depth F.png is required (only UMD-named <stem>_rgb.jpg find their depth)");
  frame.image = datasets::read_rgbd(args.rgb, frame.depth);

  frame.camera = config.camera;
  std::string scene = args.scene;
  if (!scene.empty() && !fs::exists(scene)) throw std::runtime_error(scene + ": no such scene file");
  if (scene.empty() && !args.no_scene) {
    const std::string beside = datasets::beside_rgb(args.rgb, "_scene.json");
    if (!beside.empty() && fs::exists(beside)) scene = beside;
  }
  frame.camera_source = scene.empty() ? config_name : scene;
  if (!scene.empty()) {
    frame.camera = arm::camera_from_scene(read_json_file(scene, "the scene"), config.act.world_from_base);
  }
  std::cout << "camera: from " << frame.camera_source
            << (scene.empty() ? "" : " (the base placed by act.world_from_base)") << "\n";
  return frame;
}

train::Prediction predict_frame(const train::ModelSource& source, const std::string& inference,
                                const std::vector<std::string>& overrides, const ArmFrame& frame,
                                const std::string& command, std::string* weights) {
  const bool has_model = !source.run.empty() || !source.weights.empty() || !source.config.empty();
  if (inference.empty() != has_model)
    throw std::invalid_argument(command + ": give one of --run DIR, --weights W.h5 with --config C.yaml, or "
                                          "--inference DIR");
  if (!inference.empty()) {
    *weights = inference;
    return eval::read_prediction(inference, frame.image.bgr.size());
  }
  train::PredictorOptions options;
  options.overrides = overrides;
  const train::Predictor predictor = train::Predictor::from_source(source, command, options);
  *weights = predictor.weights().string();
  return predictor.predict(frame.image.bgr, frame.image.depth, frame.rgb);
}

Eigen::Vector3d parse_point(const std::string& text, const std::string& option) {
  std::istringstream in(text);
  Eigen::Vector3d p;
  char c1 = 0, c2 = 0;
  if (!(in >> p.x() >> c1 >> p.y() >> c2 >> p.z()) || c1 != ',' || c2 != ',' || !p.allFinite() || !(in >> std::ws).eof())
    throw std::invalid_argument(option + " " + text + ": expected x,y,z in metres in the base frame (e.g. 0.5,0.2,0.05)");
  return p;
}

}  // namespace affctx::apps
