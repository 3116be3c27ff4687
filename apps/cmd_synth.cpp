// `affctx synth`: writes a synthetic dataset in the UMD part-affordance format (see synth/synth.h).
#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/command.h"
#include "synth/synth.h"

namespace {

struct SynthArgs {
  affctx::datasets::SynthOptions options;
  std::string size = "640x480";
  std::string style = "3d";
  std::string elevation, distance, distractors;
  bool v73 = false, plain = false, exact_depth = false, no_json = false;
};

// "LO:HI" or a single value -> the range; the option's name in the error.
affctx::sim::Range parse_range(const std::string& text, const char* option, double lo_limit, double hi_limit) {
  double lo = 0, hi = 0;
  char tail = 0;
  const int n = std::sscanf(text.c_str(), "%lf:%lf%c", &lo, &hi, &tail);
  if (n == 1) hi = lo;
  if ((n != 1 && n != 2) || !(lo <= hi) || lo < lo_limit || hi > hi_limit)
    throw std::runtime_error(std::string(option) + " must be LO:HI (or one value) within [" + std::to_string(lo_limit) +
                             ", " + std::to_string(hi_limit) + "]; got '" + text + "'");
  return {lo, hi};
}

affctx::apps::Registration synth_command(
    "synth", "write a synthetic dataset in the UMD part-affordance format", [](CLI::App& sub) {
      auto args = std::make_shared<SynthArgs>();
      sub.add_option("--out", args->options.out, "dataset folder to write (tools/, split files, contact sheet)")
          ->required();
      sub.add_option("--tools-per-category", args->options.tools_per_category, "tool instances per category")
          ->capture_default_str();
      sub.add_option("--frames-per-tool", args->options.frames_per_tool, "frames of each tool on the turntable")
          ->capture_default_str();
      sub.add_option("--seed", args->options.seed, "random seed (same seed, same bytes)")->capture_default_str();
      sub.add_option("--size", args->size, "frame size WxH")->capture_default_str();
      sub.add_flag("--mat73", args->v73, "write the .mat files as v7.3 (HDF5) instead of v5");
      sub.add_flag("--force", args->options.force, "replace an existing dataset in --out");
      sub.add_option("--style", args->style, "3d: tools in 3D on a turntable, oblique Kinect (default); flat: the "
                                             "first, top-down 2.5D generator")
          ->capture_default_str();
      const auto& scene = args->options.scene;
      const auto range_text = [](const affctx::sim::Range& r) {
        return std::to_string(r.lo).substr(0, 5) + ":" + std::to_string(r.hi).substr(0, 5);
      };
      sub.add_option("--elevation", args->elevation,
                     "3d: camera elevation above the table, degrees, LO:HI (default " + range_text(scene.elevation_deg) + ")");
      sub.add_option("--distance", args->distance,
                     "3d: camera to tool, metres, LO:HI (default " + range_text(scene.distance_m) + ")");
      sub.add_option("--distractors", args->distractors,
                     "3d: distractor objects per scene, LO:HI (default " + range_text(scene.distractors) + ")");
      sub.add_flag("--plain", args->plain, "3d: flat colours and a fixed lamp (no textures, no lighting randomisation)");
      sub.add_flag("--exact-depth", args->exact_depth, "3d: depth without Kinect noise or holes (whole mm)");
      sub.add_flag("--no-scene-json", args->no_json, "3d: do not write the per-frame <stem>_scene.json");
      sub.callback([args] {
        int w = 0, h = 0;
        char tail = 0;
        if (std::sscanf(args->size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0)
          throw std::runtime_error("--size must be WxH, e.g. 640x480; got '" + args->size + "'");
        args->options.width = w;
        args->options.height = h;
        args->options.mat_version = args->v73 ? affctx::datasets::MatVersion::kV73 : affctx::datasets::MatVersion::kV5;
        args->options.style = affctx::datasets::parse_synth_style(args->style);
        auto& scene = args->options.scene;
        if (!args->elevation.empty()) scene.elevation_deg = parse_range(args->elevation, "--elevation", 0, 90);
        if (!args->distance.empty()) scene.distance_m = parse_range(args->distance, "--distance", 0.2, 5);
        if (!args->distractors.empty()) scene.distractors = parse_range(args->distractors, "--distractors", 0, 20);
        if (args->plain) scene.textures = scene.random_lighting = false;
        if (args->exact_depth) scene.depth_noise = false;
        args->options.scene_json = !args->no_json;
        args->options.log = &std::cout;
        const auto report = affctx::datasets::synthesize_dataset(args->options);
        std::cout << "wrote " << report.frames << " frames of " << report.tools << " tools (" << w << "x" << h << ", "
                  << args->style << ") to " << args->options.out << " in " << report.seconds << " s\n";
        if (!report.contact_sheet.empty()) std::cout << "contact sheet: " << report.contact_sheet << "\n";
      });
    });

}  // namespace
