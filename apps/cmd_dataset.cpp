// `affctx dataset ...`: looking at a UMD-format dataset. `dataset stats` prints the frames per category and per
// affordance on each side of a split, checking every file of every frame.
#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/command.h"
#include "datasets/stats.h"

namespace {

affctx::apps::GroupRegistration group("dataset", "inspect a UMD part-affordance dataset");

struct StatsArgs {
  std::string data;
  std::string split = "category";
  double test_fraction = 0.3;
  uint64_t seed = 0;
  bool skip_bad = false;
  std::string size = "640x480";
};

affctx::apps::Registration dataset_command(
    "dataset stats", "frames per category and per affordance on each side of a split", [](CLI::App& sub) {
      auto args = std::make_shared<StatsArgs>();
      sub.add_option("--data", args->data, "dataset folder (holding tools/)")->required();
      sub.add_option("--split", args->split, "category | instance | novel | image")->capture_default_str();
      sub.add_option("--test-fraction", args->test_fraction, "image split: fraction of frames for test")
          ->capture_default_str();
      sub.add_option("--seed", args->seed, "image split: seed")->capture_default_str();
      sub.add_option("--size", args->size, "expected frame size WxH")->capture_default_str();
      sub.add_flag("--skip-bad", args->skip_bad, "count bad frames and go on instead of stopping at the first");
      sub.callback([args] {
        using namespace affctx::datasets;
        int w = 0, h = 0;
        char tail = 0;
        if (std::sscanf(args->size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0)
          throw std::runtime_error("--size must be WxH, e.g. 640x480; got '" + args->size + "'");
        std::vector<SideStats> sides;
        std::vector<std::string> incomplete;  // frames skipped at indexing (missing files), the same for both sides
        std::string root;
        for (Side side : {Side::kTrain, Side::kTest}) {
          DatasetOptions options;
          options.root = args->data;
          options.split = {args->split, args->test_fraction, args->seed};
          options.side = side;
          options.skip_bad = args->skip_bad;
          options.expected_width = w;
          options.expected_height = h;
          UmdDataset dataset(options);
          root = dataset.root();
          if (side == Side::kTrain) incomplete = dataset.bad_frames();
          sides.push_back(compute_side_stats(dataset, &std::cout));
        }
        std::cout << "dataset " << root << ", split '" << args->split << "'\n" << format_stats(sides);
        if (!incomplete.empty()) std::cout << incomplete.size() << " frame(s) with missing files skipped:\n";
        for (const auto& message : incomplete) std::cout << "  " << message << "\n";
      });
    });

}  // namespace
