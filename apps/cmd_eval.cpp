// affctx eval --run DIR | --weights W.h5 --config C.yaml [--side test|train] [--limit N]
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "apps/command.h"
#include "datasets/provenance.h"
#include "datasets/umd_dataset.h"
#include "eval/report.h"
#include "eval/zoom_pass.h"
#include "train/progress.h"
#include "train/trained_model.h"

namespace affctx::apps {
namespace {

struct EvalArgs {
  std::string run, weights, config, side, out;
  int limit = -1;
  int overlays = -1;
  bool legacy = false;
  std::vector<std::string> set;
};

void run_eval(const EvalArgs& args) {
  if (args.run.empty() == (args.weights.empty() || args.config.empty()))
    throw std::invalid_argument("eval: give either --run DIR, or both --weights W.h5 and --config C.yaml");
  train::TrainedModel trained = args.run.empty() ? train::load_trained_model(args.config, args.weights, args.set)
                                                 : train::load_trained_run(args.run, args.set);
  const train::Experiment& ex = trained.experiment;
  const std::filesystem::path out_dir = !args.out.empty() ? std::filesystem::path(args.out)
                                        : !args.run.empty() ? std::filesystem::path(args.run)
                                                            : ex.output_dir;
  datasets::DatasetOptions data_options = ex.data;
  data_options.flip = false;
  data_options.object_zoom = 0;  // frames are scored whole (a zoomed second pass is eval.zoom's)
  data_options.side = datasets::parse_side(args.side.empty() ? ex.eval.side : args.side);
  datasets::UmdDataset data(data_options);
  const int limit = args.limit >= 0 ? args.limit : ex.eval.limit;
  const size_t count = limit > 0 ? std::min<size_t>(data.size(), static_cast<size_t>(limit)) : data.size();
  if (count == 0) throw std::runtime_error("eval: the " + datasets::side_name(data_options.side) +
                                           " side of the split has no frames (" + data.root() + ")");

  eval::RunInfo info;
  info.method = ex.model.variant_name();
  info.variant = {{"attention", ex.model.attention}, {"attribute", ex.model.attribute},
                  {"mask_loss", ex.model.mask_loss}, {"multi", ex.model.multi},
                  {"config", ex.config_path.string()}, {"weights", trained.weights.string()}};
  info.data_kind = datasets::is_synthetic_dataset(data.root()) ? "synthetic" : "umd";
  info.split = data_options.split.name;
  info.side = datasets::side_name(data_options.side);
  eval::ReportOptions report_options;
  report_options.legacy_umd_averaging = args.legacy;
  const int overlays = args.overlays >= 0 ? args.overlays : ex.eval.overlays;
  report_options.overlay_limit = overlays;
  report_options.overlay_every = overlays > 0 ? std::max<int>(1, static_cast<int>(count) / overlays) : 0;
  eval::EvalReport report(out_dir, info, report_options);

  std::cout << "affctx eval: " << info.method << " (" << trained.weights.string() << ") on " << count << " "
            << info.side << " frames of " << data.root() << " [" << info.data_kind << ", split " << info.split
            << "]\n";
  train::ProgressOptions progress_options;
  progress_options.total_iterations = static_cast<int64_t>(count);
  progress_options.log_every = 50;
  train::Progress progress(std::cout, progress_options);
  const bool ranked = ex.model.ranked();
  double inference_seconds = 0;
  for (size_t i = 0; i < count; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const datasets::UmdSample sample = data.get(i);
    const datasets::FullResolutionLabels full = data.full_resolution_labels(i);
    const Tensor image = sample.image.reshape({1, 3, sample.image.size(1), sample.image.size(2)});
    AffordanceMaps maps = trained.model->infer(image, sample.scale, full.label.rows, full.label.cols);
    if (ex.eval.zoom > 1.f) {
      const datasets::FrameRecord& record = data.frame(i);
      const datasets::RawFrame raw = datasets::read_raw_frame(
          datasets::frame_paths(data.root(), record.tool, record.frame), data_options.expected_width,
          data_options.expected_height);
      maps = eval::zoom_pass(*trained.model, raw, data_options.preprocess, std::move(maps), ex.eval.zoom);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    inference_seconds += seconds;
    eval::EvalImage scored;
    scored.id = sample.id;
    scored.pred_label = maps.label;
    scored.gt_label = full.label;
    if (ranked) {
      scored.prob = std::move(maps.probability);
      scored.gt_rank = full.ranks;
    }
    const bool overlay = report_options.overlay_every > 0 && i % report_options.overlay_every == 0;
    const cv::Mat bgr = overlay ? cv::imread(datasets::frame_paths(data.root(), data.frame(i).tool, data.frame(i).frame).rgb, cv::IMREAD_COLOR) : cv::Mat();
    report.add_image(std::move(scored), bgr);
    progress.update(static_cast<int64_t>(i + 1), {}, std::nan(""), seconds);  // no learning rate to show
  }
  progress.finish();
  const nlohmann::json scores =
      report.finish({{"timing", {{"inference_seconds", inference_seconds},
                                 {"inference_images_per_second", count / std::max(1e-9, inference_seconds)}}},
                     // `affctx tables --aggregate-seeds` groups runs by the fingerprint and reports the seeds
                     {"training", {{"seed", ex.seed}, {"config_fingerprint", train::config_fingerprint(ex)}}}});
  std::cout << "\nweighted F-measure (" << info.side << ", " << count << " images):\n";
  for (const auto& key : eval::affordance_keys()) {
    const auto& v = scores["fmeasure"][std::string(key)];
    std::cout << "  " << key << ": " << (v.is_null() ? std::string("-") : std::to_string(v.get<double>())) << "\n";
  }
  const auto& avg = scores["fmeasure"]["average"];
  std::cout << "  average: " << (avg.is_null() ? std::string("-") : std::to_string(avg.get<double>())) << "\n";
  std::cout << "inference " << count / std::max(1e-9, inference_seconds) << " images/s; results in "
            << report.eval_dir().string() << "\n";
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
  sub.add_option("--out", args->out, "folder for eval/ (default: the run folder)");
  sub.add_option("--set", args->set, "override a config key (repeatable)");
  sub.add_flag("--legacy-umd-averaging", args->legacy,
               "average as the widely copied MATLAB script does (stale scores of absent affordances)");
  sub.callback([args] { run_eval(*args); });
});

}  // namespace
}  // namespace affctx::apps
