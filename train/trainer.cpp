#include "train/trainer.h"

#include <algorithm>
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

std::ostream& options_log(const TrainOptions& options) { return options.log ? *options.log : std::cout; }

}  // namespace

struct Trainer::State {
  State(const Experiment& experiment, const TrainOptions& train_options)
      : ex(experiment),
        options(train_options),
        log(train_options.log ? *train_options.log : std::cout),
        data(train_data_options(experiment)),
        init_rng(experiment.seed),
        model(experiment.model, init_rng),
        params(model.named_parameters()),
        rules(parameter_rules(experiment.solver, params)),
        checkpoints(experiment.output_dir, experiment.keep_last),
        sgd(params, sgd_options(experiment.solver), rules),
        train_rng(experiment.seed + 1) {}

  static datasets::DatasetOptions train_data_options(const Experiment& ex) {
    datasets::DatasetOptions o = ex.data;
    o.side = datasets::Side::kTrain;
    return o;
  }
  static SgdOptions sgd_options(const SolverSpec& solver) {
    SgdOptions o;
    o.momentum = static_cast<float>(solver.momentum);
    o.weight_decay = static_cast<float>(solver.weight_decay);
    o.clip_grad_norm = static_cast<float>(solver.clip_grad_norm);
    return o;
  }

  const Experiment& ex;
  const TrainOptions& options;
  std::ostream& log;
  datasets::UmdDataset data;
  Rng init_rng;
  AffContext model;
  std::vector<NamedParameter> params;
  std::vector<ParamGroupRule> rules;
  CheckpointDir checkpoints;
  Sgd sgd;
  Rng train_rng;
  std::optional<StepSchedule> schedule;
  std::optional<WeightAverage> average;
  std::vector<std::string> terms;  // the model's loss terms, then "total"
  std::optional<LossLog> loss_log;
  std::optional<Progress> progress;
  int64_t per_epoch = 0, total = 0, iteration = 0, done_here = 0;
  std::chrono::steady_clock::time_point t0;
};

Trainer::Trainer(const Experiment& ex, const TrainOptions& options) {
  std::filesystem::create_directories(ex.output_dir);
  write_file_atomically(ex.output_dir / "config.yaml", ex.resolved_yaml);
  s_ = std::make_unique<State>(ex, options);
  State& s = *s_;
  if (s.data.size() == 0)
    throw std::runtime_error("train: the training side of the split has no frames (" + s.data.root() + ")");
  const std::string split = s.data.options().split.name;
  if (ex.model.class_aware() && (split == "category" || split == "novel"))
    s.log << "warning: model.detector: classes on the " << split << " split: the test side's categories are never "
          << "trained, so its detections cannot have the right class (AffNet's configs use data.split: instance)\n";
  s.per_epoch = static_cast<int64_t>(datasets::epoch_order(s.data, nullptr).size());
  s.total = ex.solver.iterations > 0 ? ex.solver.iterations : s.per_epoch * ex.solver.epochs;
  s.model.train(true);
  // The rules before anything else (the constructor's parameter_rules stops the run on a rule that matches no
  // parameter, naming its line); then what they decide.
  s.log << describe_parameter_rules(ex.solver, s.params);
  s.sgd.disable_frozen_gradients();
  StepScheduleOptions schedule;
  schedule.base_lr = ex.solver.lr;
  schedule.gamma = ex.solver.lr_gamma;
  schedule.step_iters = static_cast<int64_t>(std::llround(ex.solver.lr_step_epochs * s.per_epoch));
  schedule.warmup_iters = ex.solver.warmup_iterations;
  s.schedule.emplace(schedule);
  s.terms = s.model.loss_term_names();
  s.terms.push_back("total");
}

Trainer::~Trainer() = default;

void Trainer::start() {
  State& s = *s_;
  const Experiment& ex = s.ex;
  std::optional<Checkpoint> resume_from;
  if (s.options.resume) {
    resume_from = s.checkpoints.load_latest(&s.log);
    if (!resume_from) s.log << "no checkpoint in " << s.checkpoints.folder().string() << ": starting from scratch\n";
  }
  if (resume_from) {
    const Checkpoint& ck = *resume_from;
    copy_into_parameters(ck.tensors, s.params, ck.path.string());
    NamedTensors optimizer = ck.optimizer;
    const NamedTensors averaged = WeightAverage::take_from(&optimizer);
    s.sgd.load_state(optimizer);
    if (ex.solver.ema_decay > 0) {
      s.average.emplace(s.params, ex.solver.ema_decay);
      s.average->load(averaged, ck.path.string());
    }
    s.train_rng.set_state(ck.metadata.at("train_rng"));
    s.iteration = ck.iteration;
    s.log << "resuming from " << ck.path.string() << " (iteration " << s.iteration << ")\n";
  } else {
    // ImageNet weights go in when a training starts, never at a resume (the checkpoint holds what they became).
    std::set<std::string> from_pretrained;
    if (!ex.pretrained.empty()) {
      const ImportReport report = import_pretrained(ex.pretrained, ex.model, s.params);
      write_file_atomically(ex.output_dir / "import_report.txt", report.text());
      s.log << report.summary() << " (report: " << (ex.output_dir / "import_report.txt").string() << ")\n";
      const std::vector<std::string> filled = report.filled_names();
      from_pretrained.insert(filled.begin(), filled.end());
    }
    std::vector<std::string> random_frozen;
    for (const std::string& name : frozen_parameters(ex.solver, s.params))
      if (!from_pretrained.count(name)) random_frozen.push_back(name);
    if (!random_frozen.empty()) {
      s.log << "warning: " << random_frozen.size() << " frozen parameters (lr_mult 0) were not loaded from "
            << "pretrained weights and stay at their random initialisation for the whole run (frozen random filters):";
      for (const std::string& name : random_frozen) s.log << " " << name;
      s.log << (ex.pretrained.empty() ? std::string("; set model.pretrained (README: Starting from ImageNet weights) or "
                                                    "lr_mult 1 for them\n")
                                      : "; " + ex.pretrained.string() + " has no tensor for them\n");
    }
    // The weight average starts from the weights the run starts from (imported ones included).
    if (ex.solver.ema_decay > 0) s.average.emplace(s.params, ex.solver.ema_decay);
  }
  // The log's columns: the model's loss terms, the total, and the global gradient norm before clipping (the first
  // thing to look at when a run diverges).
  std::vector<std::string> columns = s.terms;
  columns.push_back("grad_norm");
  s.loss_log.emplace(ex.output_dir / "loss.csv", columns,
                     s.options.resume ? std::optional<int64_t>(s.iteration) : std::nullopt);
  ProgressOptions progress;
  progress.total_iterations = s.total;
  progress.iterations_per_epoch = s.per_epoch;
  progress.log_every = ex.log_interval;
  s.progress.emplace(s.log, progress);
  s.t0 = std::chrono::steady_clock::now();
}

void Trainer::step(datasets::UmdSample sample) {
  State& s = *s_;
  const Experiment& ex = s.ex;
  const auto ti = std::chrono::steady_clock::now();
  if (ex.scale_jitter_min != 1.f || ex.scale_jitter_max != 1.f) {
    // Log-uniform, so zooming in and out by the same ratio are equally likely; drawn from train_rng, whose state
    // the checkpoints keep, so a resumed run zooms as the uninterrupted one does.
    const double factor = std::exp(s.train_rng.uniform(std::log(ex.scale_jitter_min), std::log(ex.scale_jitter_max)));
    sample = datasets::zoom_sample(sample, static_cast<float>(factor));
  }
  const Tensor image = sample.image.reshape({1, 3, sample.image.size(1), sample.image.size(2)});
  const LossTerms losses = s.model.forward_train(image, sample.scale, ground_truth_of(sample), s.train_rng);
  std::vector<double> values;
  std::vector<std::pair<std::string, double>> named;
  for (const std::string& term : s.terms) {
    const double v = term == "total" ? losses.total.item() : losses.value(term);
    if (!std::isfinite(v))
      throw std::runtime_error("train: loss term '" + term + "' is " + (std::isnan(v) ? "NaN" : "infinite") +
                               " at iteration " + iteration_text(s.iteration + 1) + " (image " + sample.id +
                               "); the last good checkpoint is in " + s.checkpoints.folder().string());
    values.push_back(v);
    named.emplace_back(term, v);
  }
  losses.total.backward();
  const double lr = s.schedule->lr_at(s.iteration);
  SgdStepStats step_stats;
  try {
    step_stats = s.sgd.step(static_cast<float>(lr));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("train: iteration " + iteration_text(s.iteration + 1) + ": " + e.what() +
                             "; the last good checkpoint is in " + s.checkpoints.folder().string());
  }
  s.sgd.zero_grad();
  if (s.average) s.average->update(s.iteration + 1);
  ++s.iteration;
  ++s.done_here;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - ti).count();
  values.push_back(step_stats.grad_norm);
  s.loss_log->append(s.iteration, values, lr, seconds);
  s.progress->update(s.iteration, named, lr, seconds);
}

void Trainer::checkpoint() {
  State& s = *s_;
  std::map<std::string, std::string> meta{{"train_rng", s.train_rng.state()}, {"config", s.ex.resolved_yaml},
                                          {"total_iterations", std::to_string(s.total)}};
  NamedTensors optimizer_state = s.sgd.state();
  if (s.average) s.average->append_to(&optimizer_state);
  const std::filesystem::path path = s.checkpoints.save(s.iteration, parameter_tensors(s.params), optimizer_state, meta);
  try {
    plot_loss_log(s.loss_log->path(), s.ex.output_dir / "loss.png");
  } catch (const std::exception& e) {
    s.progress->message(std::string("warning: loss curve not drawn: ") + e.what());
  }
  s.progress->message("checkpoint " + path.string());
}

TrainResult Trainer::finish() {
  State& s = *s_;
  const Experiment& ex = s.ex;
  s.progress->finish();
  TrainResult result;
  result.total_iterations = s.total;
  result.iterations = s.iteration;
  result.finished = s.iteration >= s.total;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.t0).count();
  result.images_per_second = result.seconds > 0 ? s.done_here / result.seconds : 0;
  result.peak_rss_bytes = memory_usage().peak_rss_bytes;
  for (const std::string& term : s.terms) result.last_losses.emplace_back(term, s.progress->running_mean(term));
  if (result.finished) {
    WeightsFile weights;
    weights.tensors = parameter_tensors(s.params);
    weights.attributes = {{"config", ex.resolved_yaml}, {"iterations", std::to_string(s.iteration)}, {"weights", "last"}};
    result.weights = ex.output_dir / "weights.h5";
    if (s.average) {
      save_weights(ex.output_dir / "weights_last.h5", weights);
      weights.tensors = s.average->tensors();
      weights.attributes["weights"] = "average (solver.ema_decay " + std::to_string(ex.solver.ema_decay) + ")";
      s.log << "last iterate: " << (ex.output_dir / "weights_last.h5").string() << "\n";
    }
    save_weights(result.weights, weights);
    s.log << "final weights" << (s.average ? " (weight average)" : "") << ": " << result.weights.string() << "\n";
  }
  return result;
}

const datasets::UmdDataset& Trainer::data() const { return s_->data; }

std::vector<datasets::SampleRef> Trainer::order_of_epoch(int64_t epoch) const {
  Rng rng(s_->ex.seed * 1000003ULL + static_cast<uint64_t>(epoch) + 17);
  return datasets::epoch_order(s_->data, &rng);
}

void Trainer::skip_to_epoch(int64_t epoch) { s_->iteration = std::max(s_->iteration, epoch * s_->per_epoch); }

int64_t Trainer::iteration() const { return s_->iteration; }
int64_t Trainer::steps_this_run() const { return s_->done_here; }
int64_t Trainer::total() const { return s_->total; }
int64_t Trainer::per_epoch() const { return s_->per_epoch; }

TrainResult run_training(const Experiment& ex, const TrainOptions& options) {
  Trainer trainer(ex, options);
  trainer.start();
  StopSignalScope signals;
  const auto stopping = [&] {
    return stop_requested() || (options.stop_after > 0 && trainer.steps_this_run() >= options.stop_after);
  };
  while (trainer.iteration() < trainer.total() && !stopping()) {
    const int64_t epoch = trainer.iteration() / trainer.per_epoch();
    datasets::Prefetcher prefetcher(trainer.data(), trainer.order_of_epoch(epoch), ex.prefetch,
                                    static_cast<size_t>(trainer.iteration() % trainer.per_epoch()));
    while (trainer.iteration() < trainer.total() && trainer.iteration() / trainer.per_epoch() == epoch) {
      std::optional<datasets::UmdSample> sample = prefetcher.next();
      if (!sample) {  // the epoch ran short (frames skipped as bad): the next epoch starts at its own iteration
        trainer.skip_to_epoch(epoch + 1);
        break;
      }
      trainer.step(std::move(*sample));
      const int64_t it = trainer.iteration();
      const bool stop = stopping();
      if (it % ex.checkpoint_interval == 0 || it == trainer.total() || stop) trainer.checkpoint();
      if (options.after_iteration) options.after_iteration(it);
      if (stop) break;
    }
  }
  TrainResult result = trainer.finish();
  if (stop_requested())
    options_log(options) << "stopped by signal " << stop_signal() << " at iteration " << result.iterations
                         << "; resume with --resume\n";
  return result;
}

}  // namespace affctx::train
