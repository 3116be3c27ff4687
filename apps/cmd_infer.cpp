// affctx infer --run R | --weights W --config C  (--rgb F.jpg [--depth F.png] | --frames DIR) [--out DIR] [--maps]
// Runs a trained model on RGB-D frames: detections.json, label.png, overlay.png (and with --maps the probability
// maps) per frame (eval/prediction_io.h), one printed line per detection.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/command.h"
#include "datasets/frame_io.h"
#include "datasets/umd_format.h"
#include "eval/prediction_io.h"
#include "model/predictor.h"

namespace affctx::apps {
namespace {

namespace fs = std::filesystem;

struct InferArgs {
  std::string run, weights, config, rgb, depth, frames, out = "infer";
  bool maps = false;
  float zoom = -1;
  std::vector<std::string> set;
};

struct FrameFiles {
  fs::path rgb, depth, out;  // out: the frame's output folder
};

std::vector<FrameFiles> list_frames(const InferArgs& args) {
  if (args.frames.empty() == args.rgb.empty())
    throw std::invalid_argument("infer: give either --rgb F.jpg (with --depth F.png) or --frames DIR");
  std::vector<FrameFiles> frames;
  if (!args.rgb.empty()) {
    FrameFiles f{args.rgb, args.depth, args.out};
    if (f.depth.empty()) {
      f.depth = datasets::beside_rgb(args.rgb, "_depth.png");
      if (f.depth.empty())
        throw std::invalid_argument("infer: --depth F.png is required (the network reads RGB-D); only UMD-named "
                                    "colour images (<stem>_rgb.jpg) find their <stem>_depth.png themselves");
    }
    frames.push_back(f);
    return frames;
  }
  if (!fs::is_directory(args.frames)) throw std::invalid_argument("infer: --frames " + args.frames + ": not a folder");
  for (const auto& entry : fs::recursive_directory_iterator(args.frames)) {
    if (!entry.is_regular_file()) continue;
    const std::string rgb = entry.path().string();
    const std::string stem = datasets::beside_rgb(rgb, "");
    if (stem.empty()) continue;
    const fs::path relative = fs::relative(entry.path().parent_path(), args.frames);
    frames.push_back({rgb, stem + "_depth.png", fs::path(args.out) / relative / fs::path(stem).filename()});
  }
  std::sort(frames.begin(), frames.end(), [](const FrameFiles& a, const FrameFiles& b) { return a.rgb < b.rgb; });
  if (frames.empty())
    throw std::invalid_argument("infer: --frames " + args.frames + ": no <stem>_rgb.jpg or <stem>_rgb.png in it");
  return frames;
}

void run_infer(const InferArgs& args) {
  const train::ModelSource source{args.run, args.config, args.weights};
  source.check("infer");
  const std::vector<FrameFiles> frames = list_frames(args);
  train::PredictorOptions options;
  options.overrides = args.set;
  if (args.zoom >= 0) options.zoom = args.zoom;
  const train::Predictor predictor = train::Predictor::from_source(source, "infer", options);
  std::cout << "affctx infer: " << predictor.experiment().model.variant_name() << " (" << predictor.weights().string()
            << "), " << frames.size() << " frame(s)\n";
  double seconds = 0;
  for (const FrameFiles& f : frames) {
    const datasets::RgbdImage image = datasets::read_rgbd(f.rgb.string(), f.depth.string());
    const train::Prediction prediction = predictor.predict(image.bgr, image.depth, f.rgb.string());
    seconds += prediction.seconds;
    eval::write_prediction(f.out, prediction, image.bgr, {f.rgb.string(), f.depth.string(), predictor.weights().string()},
                           args.maps);
    std::cout << f.rgb.string() << ": " << prediction.objects.size() << " detection(s) in " << prediction.seconds
              << " s" << (prediction.support_plane_found ? "" : " (no support plane in the depth: depth channel 0)")
              << " -> " << f.out.string() << "\n";
    for (size_t i = 0; i < prediction.objects.size(); ++i)
      std::cout << "  " << eval::describe_object(prediction.objects[i], static_cast<int>(i + 1)) << "\n";
  }
  if (frames.size() > 1) std::cout << "mean " << seconds / frames.size() << " s per frame\n";
}

Registration infer_command("infer", "Run a trained model on RGB-D frames: detections, label maps, overlays",
                           [](CLI::App& sub) {
  auto args = std::make_shared<InferArgs>();
  sub.add_option("--run", args->run, "training run folder (holds config.yaml and weights.h5)");
  sub.add_option("--weights", args->weights, "weights file (with --config)");
  sub.add_option("--config", args->config, "experiment config (with --weights)");
  sub.add_option("--rgb", args->rgb, "colour image (JPEG or PNG)");
  sub.add_option("--depth", args->depth, "its depth map: 16-bit PNG in millimetres, 0 = missing (default for a "
                                         "<stem>_rgb.jpg: the <stem>_depth.png beside it)");
  sub.add_option("--frames", args->frames, "a folder searched for <stem>_rgb.jpg + <stem>_depth.png pairs (UMD's layout)");
  sub.add_option("--out", args->out, "output folder (default: infer); with --frames one subfolder per frame")
      ->capture_default_str();
  sub.add_flag("--maps", args->maps, "also write the seven probability maps (16-bit PNG)");
  sub.add_option("--zoom", args->zoom, "zoomed second pass (default: the config's eval.zoom; 0: off)");
  sub.add_option("--set", args->set, "override a config key (repeatable)");
  sub.callback([args] { run_infer(*args); });
});

}  // namespace
}  // namespace affctx::apps
