// affctx eval --run DIR | --weights W.h5 --config C.yaml [--side test|train] [--limit N] [--no-gallery]
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/command.h"
#include "apps/report_page.h"
#include "eval/evaluate.h"
#include "model/predictor.h"

namespace affctx::apps {
namespace {

struct EvalArgs {
  std::string run, weights, config, side, out;
  int limit = -1;
  int overlays = -1;
  int workers = 0;
  bool legacy = false;
  bool no_gallery = false;
  std::vector<std::string> set;
};

void run_eval(const EvalArgs& args) {
  train::PredictorOptions predictor_options;
  predictor_options.overrides = args.set;
  const train::Predictor predictor =
      train::Predictor::from_source({args.run, args.config, args.weights}, "eval", predictor_options);
  eval::EvaluationOptions options;
  options.out_dir = !args.out.empty() ? std::filesystem::path(args.out)
                    : !args.run.empty() ? std::filesystem::path(args.run)
                                        : predictor.experiment().output_dir;
  options.side = args.side;
  options.limit = args.limit;
  options.overlays = args.overlays;
  options.legacy_umd_averaging = args.legacy;
  options.gallery = !args.no_gallery;
  options.log = &std::cout;
  options.workers = args.workers;
  eval::evaluate(predictor, options);
  // The page is a view of the files just written: if it cannot be made, they still stand.
  try {
    write_report_page({options.out_dir, {}, {}}, &std::cout);
  } catch (const std::exception& e) {
    std::cout << "warning: no report page: " << e.what() << "\n";
  }
}

Registration eval_command("eval", "Evaluate a trained run: weighted F-measures, ranked scores, overlays",
                          [](CLI::App& sub) {
  auto args = std::make_shared<EvalArgs>();
  sub.add_option("--run", args->run, "training run folder (holds config.yaml and weights.h5)");
  sub.add_option("--weights", args->weights, "weights file (with --config)");
  sub.add_option("--config", args->config, "experiment config (with --weights)");
  sub.add_option("--side", args->side, "test (default) or train side of the split")->check(CLI::IsMember({"test", "train"}));
  sub.add_option("--limit", args->limit, "evaluate only the first N frames (0: all)");
  sub.add_option("--overlays", args->overlays, "number of qualitative overlays to write");
  sub.add_flag("--no-gallery", args->no_gallery,
               "write no eval/gallery.json (the best, median and worst frame per affordance) and remove an old one");
  sub.add_option("--out", args->out, "folder for eval/ (default: the run folder)");
  sub.add_option("--set", args->set, "override a config key (repeatable)");
  sub.add_option("--workers", args->workers, "frames predicted at once, a thread each (default 0: one per core)")
      ->check(CLI::Range(0, 256));
  sub.add_flag("--legacy-umd-averaging", args->legacy,
               "average as the widely copied MATLAB script does (stale scores of absent affordances)");
  sub.callback([args] { run_eval(*args); });
});

}  // namespace
}  // namespace affctx::apps
