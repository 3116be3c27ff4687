// `affctx synth`: writes a synthetic dataset in the UMD part-affordance format (see datasets/synth.h).
#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/command.h"
#include "datasets/synth.h"

namespace {

struct SynthArgs {
  affctx::datasets::SynthOptions options;
  std::string size = "640x480";
  bool v73 = false;
};

affctx::apps::Registration reg(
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
      sub.callback([args] {
        int w = 0, h = 0;
        char tail = 0;
        if (std::sscanf(args->size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0)
          throw std::runtime_error("--size must be WxH, e.g. 640x480; got '" + args->size + "'");
        args->options.width = w;
        args->options.height = h;
        args->options.mat_version = args->v73 ? affctx::datasets::MatVersion::kV73 : affctx::datasets::MatVersion::kV5;
        const auto report = affctx::datasets::synthesize_dataset(args->options);
        std::cout << "wrote " << report.frames << " frames of " << report.tools << " tools (" << w << "x" << h
                  << ") to " << args->options.out << " in " << report.seconds << " s\n";
        if (!report.contact_sheet.empty()) std::cout << "contact sheet: " << report.contact_sheet << "\n";
      });
    });

}  // namespace
