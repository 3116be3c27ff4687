#include "train/trainer.h"

#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>

#include "datasets/prefetch.h"
#include "layers/affcontext.h"
#include "datasets/atomic_file.h"
#include "train/checkpoint.h"
#include "train/loss_log.h"
#include "train/loss_plot.h"
#include "train/lr_schedule.h"
#include "train/memory.h"
#include "train/pretrained.h"
#include "train/progress.h"
#include "train/signals.h"
#include "train/weight_average.h"
#include "train/weights_io.h"

namespace affctx::train {
namespace {

// Data order of an epoch: a function of (seed, epoch) alone, so a resumed run sees the same images.
std::vector<datasets::SampleRef> order_of_epoch(const datasets::UmdDataset& data, uint64_t seed, int64_t epoch) {
  Rng rng(seed * 1000003ULL + static_cast<uint64_t>(epoch) + 17);
  return datasets::epoch_order(data, &rng);
}

// The layers use py-faster-rcnn's inclusive corners (x2 = last pixel); the dataset gives [x1, x2) extents.
GroundTruth ground_truth_of(const datasets::UmdSample& s) {
  GroundTruth gt;
  gt.box = {s.box[0], s.box[1], s.box[2] - 1.0f, s.box[3] - 1.0f};
  gt.category = s.category_index;
  gt.attributes = s.attributes;
  gt.label = s.label;
  gt.ranks = s.ranks;
  return gt;
}

std::string iteration_text(int64_t i) { return std::to_string(i); }

}  // namespace

TrainResult run_training(const Experiment& ex, const TrainOptions& options) {
  std::ostream& log = options.log ? *options.log : std::cout;
  namespace fs = std::filesystem;
  fs::create_directories(ex.output_dir);
  write_file_atomically(ex.output_dir / "config.yaml", ex.resolved_yaml);

  datasets::DatasetOptions data_options = ex.data;
  data_options.side = datasets::Side::kTrain;
  datasets::UmdDataset data(data_options);
  if (data.size() == 0) throw std::runtime_error("train: the training side of the split has no frames (" + data.root() + ")");
  if (ex.model.class_aware() && (data_options.split.name == "category" || data_options.split.name == "novel"))
    log << "warning: model.detector: classes on the " << data_options.split.name << " split: the test side's "
        << "categories are never trained, so its detections cannot have the right class (AffNet's configs use "
        << "data.split: instance)\n";
  const int64_t per_epoch = static_cast<int64_t>(datasets::epoch_order(data, nullptr).size());
  const int64_t total = ex.solver.iterations > 0 ? ex.solver.iterations : per_epoch * ex.solver.epochs;

  Rng init_rng(ex.seed);
  AffContext model(ex.model, init_rng);
  model.train(true);
  const std::vector<NamedParameter> params = model.named_parameters();
  // The rules before anything else: a rule that matches no parameter stops the run here, naming its line.
  const std::vector<ParamGroupRule> rules = parameter_rules(ex.solver, params);
  log << describe_parameter_rules(ex.solver, params);

  CheckpointDir checkpoints(ex.output_dir, ex.keep_last);
  std::optional<Checkpoint> resume_from;
  if (options.resume) {
    resume_from = checkpoints.load_latest(&log);
    if (!resume_from) log << "no checkpoint in " << checkpoints.folder().string() << ": starting from scratch\n";
  }
  // ImageNet weights go in when a training starts, never at a resume (the checkpoint holds what they became).
  std::set<std::string> from_pretrained;
  if (!resume_from && !ex.pretrained.empty()) {
    const ImportReport report = import_pretrained(ex.pretrained, ex.model, params);
    write_file_atomically(ex.output_dir / "import_report.txt", report.text());
    log << report.summary() << " (report: " << (ex.output_dir / "import_report.txt").string() << ")\n";
    const std::vector<std::string> filled = report.filled_names();
    from_pretrained.insert(filled.begin(), filled.end());
  }
  if (!resume_from) {
    std::vector<std::string> random_frozen;
    for (const std::string& name : frozen_parameters(ex.solver, params))
      if (!from_pretrained.count(name)) random_frozen.push_back(name);
    if (!random_frozen.empty()) {
      log << "warning: " << random_frozen.size() << " frozen parameters (lr_mult 0) were not loaded from pretrained "
          << "weights and stay at their random initialisation for the whole run (frozen random filters):";
      for (const std::string& name : random_frozen) log << " " << name;
      log << (ex.pretrained.empty() ? std::string("; set model.pretrained (README: Starting from ImageNet weights) or "
                                                  "lr_mult 1 for them\n")
                                    : "; " + ex.pretrained.string() + " has no tensor for them\n");
    }
  }

  SgdOptions sgd_options;
  sgd_options.momentum = static_cast<float>(ex.solver.momentum);
  sgd_options.weight_decay = static_cast<float>(ex.solver.weight_decay);
  sgd_options.clip_grad_norm = static_cast<float>(ex.solver.clip_grad_norm);
  Sgd sgd(params, sgd_options, rules);
  sgd.disable_frozen_gradients();
  StepScheduleOptions schedule_options;
  schedule_options.base_lr = ex.solver.lr;
  schedule_options.gamma = ex.solver.lr_gamma;
  schedule_options.step_iters = static_cast<int64_t>(std::llround(ex.solver.lr_step_epochs * per_epoch));
  schedule_options.warmup_iters = ex.solver.warmup_iterations;
  const StepSchedule schedule(schedule_options);
  Rng train_rng(ex.seed + 1);
  std::optional<WeightAverage> average;
  if (ex.solver.ema_decay > 0) average.emplace(params, ex.solver.ema_decay);

  int64_t start = 0;
  if (resume_from) {
    const Checkpoint& ck = *resume_from;
    copy_into_parameters(ck.tensors, params, ck.path.string());
    NamedTensors optimizer = ck.optimizer;
    const NamedTensors averaged = WeightAverage::take_from(&optimizer);
    sgd.load_state(optimizer);
    if (average) average->load(averaged, ck.path.string());
    train_rng.set_state(ck.metadata.at("train_rng"));
    start = ck.iteration;
    log << "resuming from " << ck.path.string() << " (iteration " << start << ")\n";
  }

  std::vector<std::string> terms{"rpn_cls", "rpn_bbox", "cls", "bbox"};
  if (ex.model.attribute) terms.push_back("attribute");
  terms.push_back("mask");
  terms.push_back("total");
  const std::vector<std::string> log_columns = [&] {
    std::vector<std::string> c = terms;
    c.push_back("grad_norm");  // global gradient norm before clipping: the first thing to look at when it diverges
    return c;
  }();
  LossLog loss_log(ex.output_dir / "loss.csv", log_columns,
                   options.resume ? std::optional<int64_t>(start) : std::nullopt);

  ProgressOptions progress_options;
  progress_options.total_iterations = total;
  progress_options.iterations_per_epoch = per_epoch;
  progress_options.log_every = ex.log_interval;
  Progress progress(log, progress_options);

  auto save_checkpoint = [&](int64_t iteration) {
    std::map<std::string, std::string> meta{{"train_rng", train_rng.state()}, {"config", ex.resolved_yaml},
                                            {"total_iterations", std::to_string(total)}};
    NamedTensors optimizer_state = sgd.state();
    if (average) average->append_to(&optimizer_state);
    const fs::path path = checkpoints.save(iteration, parameter_tensors(params), optimizer_state, meta);
    try {
      plot_loss_log(loss_log.path(), ex.output_dir / "loss.png");
    } catch (const std::exception& e) {
      progress.message(std::string("warning: loss curve not drawn: ") + e.what());
    }
    progress.message("checkpoint " + path.string());
  };

  StopSignalScope signals;
  TrainResult result;
  result.total_iterations = total;
  const auto t0 = std::chrono::steady_clock::now();
  int64_t it = start;
  int64_t done_here = 0;
  while (it < total) {
    const int64_t epoch = it / per_epoch;
    datasets::Prefetcher prefetcher(data, order_of_epoch(data, ex.seed, epoch), ex.prefetch,
                                    static_cast<size_t>(it % per_epoch));
    while (it < total && it / per_epoch == epoch) {
      const auto ti = std::chrono::steady_clock::now();
      std::optional<datasets::UmdSample> sample = prefetcher.next();
      if (!sample) {  // the epoch ran short (frames skipped as bad): move on to the next epoch
        it = (epoch + 1) * per_epoch;
        break;
      }
      if (ex.scale_jitter_min != 1.f || ex.scale_jitter_max != 1.f) {
        // Log-uniform, so zooming in and out by the same ratio are equally likely; drawn from train_rng, whose
        // state the checkpoints keep, so a resumed run zooms as the uninterrupted one does.
        const double factor = std::exp(train_rng.uniform(std::log(ex.scale_jitter_min), std::log(ex.scale_jitter_max)));
        *sample = datasets::zoom_sample(*sample, static_cast<float>(factor));
      }
      const Tensor image = sample->image.reshape({1, 3, sample->image.size(1), sample->image.size(2)});
      const LossTerms losses = model.forward_train(image, sample->scale, ground_truth_of(*sample), train_rng);
      std::vector<double> values;
      std::vector<std::pair<std::string, double>> named;
      for (const std::string& term : terms) {
        double v = 0;
        if (term == "total") {
          v = losses.total.item();
        } else {
          for (const auto& [name, var] : losses.terms)
            if (name == term) v = var.item();
        }
        if (!std::isfinite(v))
          throw std::runtime_error("train: loss term '" + term + "' is " + (std::isnan(v) ? "NaN" : "infinite") +
                                   " at iteration " + iteration_text(it + 1) + " (image " + sample->id +
                                   "); the last good checkpoint is in " + checkpoints.folder().string());
        values.push_back(v);
        named.emplace_back(term, v);
      }
      losses.total.backward();
      const double lr = schedule.lr_at(it);
      SgdStepStats step_stats;
      try {
        step_stats = sgd.step(static_cast<float>(lr));
      } catch (const std::runtime_error& e) {
        throw std::runtime_error("train: iteration " + iteration_text(it + 1) + ": " + e.what() +
                                 "; the last good checkpoint is in " + checkpoints.folder().string());
      }
      sgd.zero_grad();
      if (average) average->update(it + 1);
      ++it;
      ++done_here;
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - ti).count();
      values.push_back(step_stats.grad_norm);
      loss_log.append(it, values, lr, seconds);
      progress.update(it, named, lr, seconds);
      const bool stop = stop_requested() || (options.stop_after > 0 && done_here >= options.stop_after);
      if (it % ex.checkpoint_interval == 0 || it == total || stop) save_checkpoint(it);
      if (options.after_iteration) options.after_iteration(it);
      if (stop) break;
    }
    if (stop_requested() || (options.stop_after > 0 && done_here >= options.stop_after)) break;
  }
  progress.finish();
  result.iterations = it;
  result.finished = it >= total;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.images_per_second = result.seconds > 0 ? done_here / result.seconds : 0;
  result.peak_rss_bytes = memory_usage().peak_rss_bytes;
  for (const std::string& term : terms) result.last_losses.emplace_back(term, progress.running_mean(term));
  if (stop_requested()) log << "stopped by signal " << stop_signal() << " at iteration " << it << "; resume with --resume\n";
  if (result.finished) {
    WeightsFile weights;
    weights.tensors = parameter_tensors(params);
    weights.attributes = {{"config", ex.resolved_yaml}, {"iterations", std::to_string(it)}, {"weights", "last"}};
    result.weights = ex.output_dir / "weights.h5";
    if (average) {
      save_weights(ex.output_dir / "weights_last.h5", weights);
      weights.tensors = average->tensors();
      weights.attributes["weights"] = "average (solver.ema_decay " + std::to_string(ex.solver.ema_decay) + ")";
      log << "last iterate: " << (ex.output_dir / "weights_last.h5").string() << "\n";
    }
    save_weights(result.weights, weights);
    log << "final weights" << (average ? " (weight average)" : "") << ": " << result.weights.string() << "\n";
  }
  return result;
}

}  // namespace affctx::train
