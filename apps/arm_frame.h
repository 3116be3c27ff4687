// What the arm commands (act, plan) share: one RGB-D frame with the camera that saw it, and the prediction on it
// from a model or from an earlier `affctx infer`.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "robot/act.h"
#include "datasets/frame_io.h"
#include "model/predictor.h"

namespace affctx::apps {

struct ArmFrameArgs {
  std::string rgb, depth, scene;  // depth: default <stem>_depth.png; scene: default <stem>_scene.json if present
  bool no_scene = false;
};

struct ArmFrame {
  datasets::RgbdImage image;
  std::string rgb, depth;     // the files read
  arm::Camera camera;
  std::string camera_source;  // the scene JSON, or the arm config's name
};

// Reads the frame; its camera from the frame's scene JSON (the 3D synthetic world, the base placed by
// act.world_from_base) unless none or no_scene, else the arm config's. Prints where the camera came from.
ArmFrame load_arm_frame(const ArmFrameArgs& args, const arm::ActConfig& config, const std::string& config_name,
                        const std::string& command);

// The model's prediction on the frame, or (inference not empty) the one an `affctx infer` folder holds. Sets
// `weights` to what made it. One of the two must be given (checked: "<command>: give one of ...").
train::Prediction predict_frame(const train::ModelSource& source, const std::string& inference,
                                const std::vector<std::string>& overrides, const ArmFrame& frame,
                                const std::string& command, std::string* weights);

// "x,y,z" in metres; std::invalid_argument naming the option otherwise.
Eigen::Vector3d parse_point(const std::string& text, const std::string& option);

}  // namespace affctx::apps
