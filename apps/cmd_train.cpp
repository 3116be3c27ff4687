// affctx train --config C.yaml [--out DIR] [--resume] [--set k=v ...]
#include <iostream>
#include <memory>

#include "apps/command.h"
#include "train/trainer.h"

namespace affctx::apps {
namespace {

struct TrainArgs {
  std::string config;
  std::string out;
  bool resume = false;
  int64_t stop_after = 0;
  std::vector<std::string> set;
};

Registration train_command("train", "Train an AffContext variant from a YAML config (checkpoints, resume, curves)",
                           [](CLI::App& sub) {
  auto args = std::make_shared<TrainArgs>();
  sub.add_option("--config,-c", args->config, "experiment config, e.g. configs/affcontext_cpu.yaml")
      ->required()->check(CLI::ExistingFile);
  sub.add_option("--out,-o", args->out, "output directory (default: output_dir of the config, or runs/<config name>)");
  sub.add_flag("--resume", args->resume, "continue from the newest readable checkpoint in the output directory");
  sub.add_option("--set", args->set, "override a config key, e.g. --set solver.lr=0.0005 (repeatable)");
  sub.add_option("--stop-after", args->stop_after, "stop with a checkpoint after N iterations of this invocation");
  sub.callback([args] {
    std::vector<std::string> overrides = args->set;
    if (!args->out.empty()) overrides.push_back("output_dir=" + args->out);
    const train::Experiment experiment = train::load_experiment(args->config, overrides);
    std::cout << "affctx train: " << experiment.name << " -> " << experiment.output_dir.string() << "\n";
    train::TrainOptions options;
    options.resume = args->resume;
    options.stop_after = args->stop_after;
    const train::TrainResult r = train::run_training(experiment, options);
    std::cout << "iterations " << r.iterations << "/" << r.total_iterations << " in " << r.seconds << " s ("
              << r.images_per_second << " images/s), peak memory " << r.peak_rss_bytes / (1 << 20) << " MiB\n";
    std::cout << "loss curve: " << (experiment.output_dir / "loss.png").string() << "\n";
  });
});

}  // namespace
}  // namespace affctx::apps
