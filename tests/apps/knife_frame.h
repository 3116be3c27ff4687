// Shared by the command tests (act, plan): a rendered knife frame of the 3D world written as UMD names it, with
// its scene JSON (the camera), and its ground-truth labels as an `affctx infer` folder, so that the commands'
// outcomes do not hang on a trained model.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "datasets/preprocess.h"
#include "synth/synth.h"
#include "eval/prediction_io.h"

namespace affctx::testing {

struct KnifeFrame {
  std::filesystem::path dir, rgb, depth, scene, inference;
  Box tight{};  // the tight box of the knife's labels
};

// In a fresh folder <temp>/affctx_<prefix>_<pid>_<name>; the detection's box is the tight box grown by 8 pixels.
inline KnifeFrame write_knife_frame(const std::string& prefix, const std::string& name) {
  namespace fs = std::filesystem;
  KnifeFrame f;
  f.dir = fs::temp_directory_path() / ("affctx_" + prefix + "_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(f.dir);
  fs::create_directories(f.dir);
  datasets::SynthOptions options;
  options.seed = 5;
  std::string json;
  const datasets::RawFrame raw = datasets::synth_frame(options, "knife", 1, 2, &json);
  f.rgb = f.dir / "knife_01_00000002_rgb.jpg";
  f.depth = f.dir / "knife_01_00000002_depth.png";
  f.scene = f.dir / "knife_01_00000002_scene.json";
  cv::imwrite(f.rgb.string(), raw.bgr);
  cv::imwrite(f.depth.string(), raw.depth);
  std::ofstream(f.scene) << json;
  train::Prediction truth;
  truth.label = raw.label;
  train::PredictedObject object;
  f.tight = datasets::tight_box(raw.label);
  object.box = {f.tight[0] - 8, f.tight[1] - 8, f.tight[2] + 8, f.tight[3] + 8};
  object.objectness = 1;
  train::count_affordances(truth.label, {}, object);
  truth.objects = {object};
  f.inference = f.dir / "truth";
  eval::write_prediction(f.inference, truth, raw.bgr, {f.rgb.string(), f.depth.string(), "ground truth"}, false);
  return f;
}

}  // namespace affctx::testing
