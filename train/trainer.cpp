#include "train/trainer.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>

#include "autograd/ops.h"
#include "datasets/prefetch.h"
#include "layers/affcontext.h"
#include "core/atomic_file.h"
#include "model/checkpoint.h"
#include "train/loss_log.h"
#include "train/loss_plot.h"
#include "train/lr_schedule.h"
#include "train/memory.h"
#include "train/run_record.h"
#include "model/pretrained.h"
#include "core/progress.h"
#include "train/signals.h"
#include "train/sgd.h"
#include "train/weight_average.h"
#include "model/weights_io.h"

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

// The seed of the Rng of the image at `position` of a run seeded `seed` (splitmix64 of the pair): each image's
// randomness is its own, whichever rank and whichever iteration of a batch takes it.
uint64_t image_seed(uint64_t seed, int64_t position) {
  uint64_t z = seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(position) + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A stream that drops what it is given: ranks other than 0 print nothing.
struct NullStream : std::ostream {
  struct Buffer : std::streambuf {
    int overflow(int c) override { return c; }
  } buffer;
  NullStream() : std::ostream(&buffer) {}
};

std::ostream& options_log(const TrainOptions& options) { return options.log ? *options.log : std::cout; }

}  // namespace

struct Trainer::State {
  State(const Experiment& experiment, const TrainOptions& train_options)
      : ex(experiment),
        options(train_options),
        comm(train_options.comm ? *train_options.comm : Communicator::world()),
        log(comm.is_root() ? (train_options.log ? *train_options.log : std::cout) : quiet),
        data(train_data_options(experiment)),
        init_rng(experiment.seed),
        model(experiment.model, init_rng),
        params(model.named_parameters()),
        rules(parameter_rules(experiment.solver, params)),
        checkpoints(experiment.output_dir, experiment.keep_last),
        sgd(params, sgd_options(experiment.solver), rules) {}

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

  // The position after an iteration that starts at `p`: B images on, or the next epoch's start when the rest of
  // this epoch holds fewer than B.
  int64_t advance(int64_t p) const {
    p += batch;
    return p % per_epoch_images + batch > per_epoch_images ? next_epoch_start(p) : p;
  }
  int64_t next_epoch_start(int64_t p) const { return (p / per_epoch_images + 1) * per_epoch_images; }
  int64_t steps_from(int64_t p) const {
    int64_t n = 0;
    for (; p < total_images; p = advance(p)) ++n;
    return n;
  }
  double lr_at(int64_t p) const { return schedule->lr_at(p / ex.solver.base_batch) * lr_scale; }
  std::string where_checkpoints() const { return "; the last good checkpoint is in " + checkpoints.folder().string(); }
  // step()'s parts: this rank's images forward and backward, their loss terms summed into `sums` (returns why
  // it failed, empty when it did not); the ranks' agreement on how the iteration went; the iteration's log row.
  std::string forward_backward(Batch& fetched, int64_t iteration, std::vector<double>& sums);
  std::vector<int64_t> agree(const std::string& failure, bool short_batch,
                             std::chrono::steady_clock::time_point step_start);
  // What run.json says of the run now: `status`, and this invocation's numbers so far (`result`).
  RunFacts run_facts(const std::string& status, const TrainResult& result) const;
  // start()'s parts, each this rank's own work: a resume from `ck`, or the pretrained weights of a fresh start.
  void load_checkpoint(const Checkpoint& ck);
  void import_pretrained_weights();
  void log_iteration(const std::vector<double>& sums, double lr, double grad_norm,
                     std::chrono::steady_clock::time_point step_start);
  // Every rank must hold the same parameters (after the broadcast, a resume, and at each checkpoint).
  void check_replicas(const std::string& when) const {
    if (comm.size() == 1) return;
    const auto [lowest, highest] = comm.min_max(static_cast<int64_t>(parameter_digest(params)));
    if (lowest != highest)
      throw RanksAgreedError("train: the parameters differ between the ranks " + when +
                                 " (the replicas must stay bit-identical)" + where_checkpoints(),
                             RanksAgreedError::kEveryRank, comm.size(), comm.is_root());
  }

  const Experiment& ex;
  const TrainOptions& options;
  const Communicator& comm;
  NullStream quiet;
  std::ostream& log;
  datasets::UmdDataset data;
  Rng init_rng;
  AffContext model;
  std::vector<NamedParameter> params;
  std::vector<ParamGroupRule> rules;
  CheckpointDir checkpoints;
  Sgd sgd;
  std::optional<GradientAverager> averager;
  std::optional<StepSchedule> schedule;
  std::optional<WeightAverage> average;
  std::vector<std::string> terms;  // the model's loss terms, then "total"
  std::optional<LossLog> loss_log;
  std::optional<RunRecord> record;  // rank 0's RUN/run.json
  std::optional<Progress> progress;
  int64_t ims = 1, batch = 1;      // images per rank and over all ranks, per iteration
  double lr_scale = 1;
  int64_t per_epoch_images = 0, total_images = 0;
  int64_t position = 0, iteration = 0, done_here = 0;
  bool stop_anywhere = false;
  bool plot_warned = false;  // the loss curve could not be drawn (said once)
  double allreduce_seconds = 0;
  double wait_seconds = 0, compute_seconds = 0;
  std::chrono::steady_clock::time_point t0;
};

Trainer::Trainer(const Experiment& ex, const TrainOptions& options) {
  // Each rank sets up on its own (no collective before start()): an error on any rank (no dataset, a bad model
  // key, an output folder that cannot be made) is agreed on, so that every rank leaves here together.
  const Communicator& comm = options.comm ? *options.comm : Communicator::world();
  run_agreed(comm, [&] { set_up(ex, options); });
  // The sample cache filled (by one process; the other ranks wait) before the first iteration, not inside it, and
  // only once every rank has set up: no rank spends minutes filling it for a job that another rank's error ended.
  run_agreed(comm, [&] { s_->data.open_cache(); });
}

void Trainer::set_up(const Experiment& ex, const TrainOptions& options) {
  const Communicator& comm = options.comm ? *options.comm : Communicator::world();
  if (comm.is_root()) {
    std::filesystem::create_directories(ex.output_dir);
    write_file_atomically(ex.output_dir / "config.yaml", ex.resolved_yaml);
  }
  s_ = std::make_unique<State>(ex, options);
  State& s = *s_;
  if (s.data.size() == 0)
    throw std::runtime_error("train: the training side of the split has no frames (" + s.data.root() + ")");
  const std::string split = s.data.options().split.name;
  if (ex.model.class_aware() && (split == "category" || split == "novel"))
    s.log << "warning: model.detector: classes on the " << split << " split: the test side's categories are never "
          << "trained, so its detections cannot have the right class (AffNet's configs use data.split: instance)\n";
  s.ims = ex.solver.ims_per_batch;
  s.batch = s.ims * comm.size();
  s.per_epoch_images = static_cast<int64_t>(datasets::epoch_order(s.data, nullptr).size());
  if (s.per_epoch_images < s.batch)
    throw std::runtime_error("train: an epoch holds " + std::to_string(s.per_epoch_images) + " images, fewer than "
                             "the effective batch of " + std::to_string(s.batch) + " (" + std::to_string(comm.size()) +
                             " ranks x solver.ims_per_batch " + std::to_string(s.ims) + ")");
  s.total_images = ex.solver.iterations > 0 ? ex.solver.iterations * ex.solver.base_batch
                                            : s.per_epoch_images * ex.solver.epochs;
  const double batch_ratio = static_cast<double>(s.batch) / ex.solver.base_batch;
  s.lr_scale = ex.solver.lr_scaling == "linear" ? batch_ratio
               : ex.solver.lr_scaling == "sqrt" ? std::sqrt(batch_ratio)
                                                : 1.0;
  s.model.train(true);
  // The rules before anything else (the constructor's parameter_rules stops the run on a rule that matches no
  // parameter, naming its line); then what they decide.
  s.log << describe_parameter_rules(ex.solver, s.params);
  s.sgd.disable_frozen_gradients();
  std::vector<NamedParameter> trainable;
  for (const NamedParameter& p : s.params)
    if (p.second.requires_grad()) trainable.push_back(p);
  s.averager.emplace(std::move(trainable));
  StepScheduleOptions schedule;
  schedule.base_lr = ex.solver.lr;
  schedule.gamma = ex.solver.lr_gamma;
  schedule.step_iters = static_cast<int64_t>(
      std::llround(ex.solver.lr_step_epochs * s.per_epoch_images / static_cast<double>(ex.solver.base_batch)));
  schedule.warmup_iters = ex.solver.warmup_iterations;
  s.schedule.emplace(schedule);
  s.terms = s.model.loss_term_names();
  s.terms.push_back("total");
  if (s.batch != ex.solver.base_batch || comm.size() > 1)
    s.log << "data parallel: " << comm.size() << " rank(s) x " << s.ims << " image(s) = effective batch " << s.batch
          << "; learning rate " << ex.solver.lr * s.lr_scale << " (solver.lr " << ex.solver.lr << " for "
          << ex.solver.base_batch << " image(s), lr_scaling " << ex.solver.lr_scaling << "); "
          << s.averager->buckets() << " allreduce bucket(s)\n";
}

Trainer::~Trainer() = default;

// This rank's parameters, optimiser state (and weight average) from the checkpoint, and its position.
void Trainer::State::load_checkpoint(const Checkpoint& ck) {
  copy_into_parameters(ck.tensors, params, ck.path.string());
  NamedTensors optimizer = ck.optimizer;
  const NamedTensors averaged = WeightAverage::take_from(&optimizer);
  sgd.load_state(optimizer);
  if (ex.solver.ema_decay > 0) {
    average.emplace(params, ex.solver.ema_decay);
    average->load(averaged, ck.path.string());
  }
  iteration = ck.iteration;
  // Checkpoints from before the position was kept were all of one image per iteration.
  const auto kept_position = ck.metadata.find("position");
  position = kept_position != ck.metadata.end() ? std::stoll(kept_position->second) : ck.iteration;
  const auto kept_batch = ck.metadata.find("effective_batch");
  const int64_t old_batch = kept_batch != ck.metadata.end() ? std::stoll(kept_batch->second) : 1;
  log << "resuming from " << ck.path.string() << " (iteration " << iteration << ", image " << position
      << " of the schedule)";
  if (old_batch != batch)
    log << "; its effective batch was " << old_batch << ", now " << batch << ": the rest of the epoch is "
        << "re-sharded over " << comm.size() << " rank(s)";
  log << "\n";
}

RunFacts Trainer::State::run_facts(const std::string& status, const TrainResult& result) const {
  RunFacts facts;
  facts.name = ex.name;
  // Absolute: a report made later, from another folder, still finds it.
  if (!ex.config_path.empty()) facts.config = std::filesystem::absolute(ex.config_path).lexically_normal();
  facts.status = status;
  facts.iterations = result.iterations;
  facts.total_iterations = result.total_iterations;
  facts.ranks = comm.size();
  facts.threads_per_rank = omp_get_max_threads();
  facts.effective_batch = batch;
  facts.seconds = result.seconds;
  facts.images_per_second = result.images_per_second;
  facts.peak_rss_bytes = result.peak_rss_bytes;
  facts.affctx_version = options.program_version;
  return facts;
}

// ImageNet weights go in when a training starts, never at a resume (the checkpoint holds what they became).
void Trainer::State::import_pretrained_weights() {
  std::set<std::string> from_pretrained;
  if (!ex.pretrained.empty()) {
    const ImportReport report = import_pretrained(ex.pretrained, ex.model, params);
    if (comm.is_root()) write_file_atomically(ex.output_dir / "import_report.txt", report.text());
    log << report.summary() << " (report: " << (ex.output_dir / "import_report.txt").string() << ")\n";
    const std::vector<std::string> filled = report.filled_names();
    from_pretrained.insert(filled.begin(), filled.end());
  }
  std::vector<std::string> random_frozen;
  for (const std::string& name : frozen_parameters(ex.solver, params))
    if (!from_pretrained.count(name)) random_frozen.push_back(name);
  if (!random_frozen.empty()) {
    log << "warning: " << random_frozen.size() << " frozen parameters (lr_mult 0) were not loaded from "
        << "pretrained weights and stay at their random initialisation for the whole run (frozen random filters):";
    for (const std::string& name : random_frozen) log << " " << name;
    log << (ex.pretrained.empty() ? std::string("; set model.pretrained (docs/design/pretrained.md) or "
                                                "lr_mult 1 for them\n")
                                  : "; " + ex.pretrained.string() + " has no tensor for them\n");
  }
}

// Each rank's own work between the collectives runs agreed (run_agreed): an unreadable checkpoint, a refused
// pretrained file or a loss log that cannot be opened, on any rank, stops every rank there, together.
void Trainer::start() {
  State& s = *s_;
  const Experiment& ex = s.ex;
  std::optional<Checkpoint> resume_from;
  run_agreed(s.comm, [&] {
    if (!s.options.resume) return;
    resume_from = s.checkpoints.load_latest(&s.log);
    if (!resume_from) s.log << "no checkpoint in " << s.checkpoints.folder().string() << ": starting from scratch\n";
  });
  // Every rank must resume from the same checkpoint, or all start afresh.
  const auto [lowest, highest] = s.comm.min_max(resume_from ? resume_from->iteration : -1);
  if (lowest != highest)
    throw RanksAgreedError("train: the ranks found different checkpoints in " + s.checkpoints.folder().string() +
                               " (iterations " + std::to_string(lowest) + " and " + std::to_string(highest) +
                               "): every rank must see the same output folder (a shared filesystem)",
                           RanksAgreedError::kEveryRank, s.comm.size(), s.comm.is_root());
  if (resume_from) {
    run_agreed(s.comm, [&] { s.load_checkpoint(*resume_from); });
    s.check_replicas("after the resume");
  } else {
    run_agreed(s.comm, [&] { s.import_pretrained_weights(); });
    // Rank 0's initial weights on every rank (they are equal already, from the shared seed; this makes it so).
    broadcast_parameters(s.comm, s.params);
    // The weight average starts from the weights the run starts from (imported ones included).
    if (ex.solver.ema_decay > 0) s.average.emplace(s.params, ex.solver.ema_decay);
  }
  run_agreed(s.comm, [&] {
    if (!s.comm.is_root()) return;
    // The log's columns: the model's loss terms, the total, and the global gradient norm before clipping (the first
    // thing to look at when a run diverges).
    std::vector<std::string> columns = s.terms;
    columns.push_back("grad_norm");
    s.loss_log.emplace(ex.output_dir / "loss.csv", columns,
                       s.options.resume ? std::optional<int64_t>(s.iteration) : std::nullopt);
    s.record.emplace(ex.output_dir, resume_from.has_value());
    TrainResult so_far;
    so_far.iterations = s.iteration;
    so_far.total_iterations = total();
    so_far.peak_rss_bytes = memory_usage().peak_rss_bytes;
    s.record->write(s.run_facts("running", so_far));
  });
  ProgressOptions progress;
  progress.total_iterations = total();
  progress.iterations_per_epoch = per_epoch();
  progress.images_per_iteration = s.batch;
  progress.log_every = ex.log_interval;
  // mpirun gives each rank a pseudo-terminal whatever its own output is: lines, not a bar, under MPI.
  if (launched_by_mpi()) progress.style = ProgressStyle::Plain;
  s.progress.emplace(s.log, progress);
  s.t0 = std::chrono::steady_clock::now();
}

std::string Trainer::State::forward_backward(Batch& fetched, int64_t iteration, std::vector<double>& sums) {
  std::string failure;
  try {
    if (options.before_step) options.before_step(iteration, fetched.images);
    // Each image's loss is scaled by 1 / (images over all ranks): the ranks' summed gradients are the mean.
    const double loss_scale = 1.0 / static_cast<double>(batch);
    for (int64_t i = 0; i < ims; ++i) {
      datasets::UmdSample sample = std::move(fetched.images[static_cast<size_t>(i)]);
      Rng rng(image_seed(ex.seed, position + comm.rank() * ims + i));
      if (ex.scale_jitter_min != 1.f || ex.scale_jitter_max != 1.f) {
        // Log-uniform, so zooming in and out by the same ratio are equally likely.
        const double factor = std::exp(rng.uniform(std::log(ex.scale_jitter_min), std::log(ex.scale_jitter_max)));
        sample = datasets::zoom_sample(sample, static_cast<float>(factor));
      }
      const Tensor image = sample.image.reshape({1, 3, sample.image.size(1), sample.image.size(2)});
      const LossTerms losses = model.forward_train(image, sample.scale, ground_truth_of(sample), rng);
      for (size_t t = 0; t < terms.size(); ++t) {
        const std::string& term = terms[t];
        const double v = term == "total" ? losses.total.item() : losses.value(term);
        if (!std::isfinite(v)) {
          failure = "train: loss term '" + term + "' is " + (std::isnan(v) ? "NaN" : "infinite") + " at iteration " +
                    iteration_text(iteration) + " (image " + sample.id + ")" + where_checkpoints();
          break;
        }
        sums[t] += v;
      }
      if (!failure.empty()) break;
      (loss_scale == 1.0 ? losses.total : mul_scalar(losses.total, loss_scale)).backward();
    }
    // On one process the optimiser finds a non-finite gradient; over ranks the sum would hide whose it was.
    if (failure.empty() && comm.size() > 1) {
      const std::string bad = averager->first_non_finite();
      if (!bad.empty())
        failure = "train: the gradient of '" + bad + "' is not finite (NaN or inf) at iteration " +
                  iteration_text(iteration) + where_checkpoints();
    }
  } catch (const std::exception& e) {
    failure = std::string(e.what()) + " (iteration " + iteration_text(iteration) + ")" + where_checkpoints();
  }
  return failure;
}

// The ranks agree: who failed (rank + 1, the highest), whether a batch ran short, whether a stop was asked for,
// and which parameters have gradients anywhere.
std::vector<int64_t> Trainer::State::agree(const std::string& failure, bool short_batch,
                                           std::chrono::steady_clock::time_point step_start) {
  std::vector<int64_t> agreement = {failure.empty() ? 0 : comm.rank() + 1, short_batch ? 1 : 0,
                                    train::stop_requested() ? 1 : 0};
  const std::vector<int64_t> defined = averager->defined_flags();
  agreement.insert(agreement.end(), defined.begin(), defined.end());
  const auto ta = std::chrono::steady_clock::now();
  comm.allreduce_max(agreement.data(), agreement.size());
  compute_seconds += std::chrono::duration<double>(ta - step_start).count();
  wait_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - ta).count();
  return agreement;
}

// The logged losses: means over the images of the iteration, all ranks'.
void Trainer::State::log_iteration(const std::vector<double>& sums, double lr, double grad_norm,
                                   std::chrono::steady_clock::time_point step_start) {
  std::vector<double> values;
  std::vector<std::pair<std::string, double>> named;
  for (size_t t = 0; t < terms.size(); ++t) {
    values.push_back(sums[t] / static_cast<double>(batch));
    named.emplace_back(terms[t], values.back());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - step_start).count();
  values.push_back(grad_norm);
  if (loss_log) loss_log->append(iteration, values, lr, seconds);
  progress->update(iteration, named, lr, seconds);
}

bool Trainer::step(Batch batch) {
  State& s = *s_;
  const Communicator& comm = s.comm;
  const auto ti = std::chrono::steady_clock::now();
  const int64_t iteration = s.iteration + 1;
  std::string failure = batch.error;
  const bool short_batch = failure.empty() && static_cast<int64_t>(batch.images.size()) < s.ims;
  std::vector<double> sums(s.terms.size(), 0.0);
  if (failure.empty() && !short_batch) failure = s.forward_backward(batch, iteration, sums);
  const std::vector<int64_t> agreement = s.agree(failure, short_batch, ti);
  s.stop_anywhere = agreement[2] != 0;
  if (agreement[0] != 0) {
    s.sgd.zero_grad();
    const int failed = static_cast<int>(agreement[0] - 1);
    const std::string message = comm.broadcast(failure, failed);
    throw RanksAgreedError(message, failed, comm.size(), comm.rank() == failed);
  }
  if (agreement[1] != 0) {  // some rank's share of the epoch ran out: the next epoch starts
    s.sgd.zero_grad();
    s.position = s.next_epoch_start(s.position);
    return false;
  }
  if (comm.size() > 1) {
    s.averager->sum(comm, std::vector<int64_t>(agreement.begin() + 3, agreement.end()));
    s.allreduce_seconds += s.averager->seconds_last();
    comm.allreduce_sum(sums.data(), sums.size());
  }
  if (s.options.after_gradients) s.options.after_gradients(iteration, s.params);
  const double lr = s.lr_at(s.position);
  SgdStepStats step_stats;
  try {
    step_stats = s.sgd.step(static_cast<float>(lr));
  } catch (const std::runtime_error& e) {
    // The averaged gradients are the same on every rank, so every rank refuses the step alike.
    throw RanksAgreedError("train: iteration " + iteration_text(iteration) + ": " + e.what() + s.where_checkpoints(),
                           RanksAgreedError::kEveryRank, comm.size(), comm.is_root());
  }
  s.sgd.zero_grad();
  if (s.average) s.average->update(iteration);
  s.iteration = iteration;
  ++s.done_here;
  s.position = s.advance(s.position);
  s.log_iteration(sums, lr, step_stats.grad_norm, ti);
  return true;
}

void Trainer::checkpoint() {
  State& s = *s_;
  s.check_replicas("at iteration " + std::to_string(s.iteration));
  if (s.comm.is_root()) {
    std::map<std::string, std::string> meta{{"position", std::to_string(s.position)},
                                            {"effective_batch", std::to_string(s.batch)},
                                            {"ranks", std::to_string(s.comm.size())},
                                            {"config", s.ex.resolved_yaml},
                                            {"total_iterations", std::to_string(total())}};
    NamedTensors optimizer_state = s.sgd.state();
    if (s.average) s.average->append_to(&optimizer_state);
    const std::filesystem::path path =
        s.checkpoints.save(s.iteration, parameter_tensors(s.params), optimizer_state, meta);
    try {
      LossPlotOptions plot;
      plot.images_per_iteration = static_cast<double>(s.batch);
      plot.title = s.ex.name;
      plot_loss_log(s.loss_log->path(), s.ex.output_dir / "loss.png", plot);
    } catch (const std::exception& e) {
      // Said once: a machine without gnuplot would otherwise repeat it at every checkpoint.
      if (!s.plot_warned) s.progress->message(std::string("warning: loss curve not drawn: ") + e.what());
      s.plot_warned = true;
    }
    s.progress->message("checkpoint " + path.string());
  }
}

TrainResult Trainer::finish() {
  State& s = *s_;
  const Experiment& ex = s.ex;
  s.progress->finish();
  TrainResult result;
  result.total_iterations = total();
  result.iterations = s.iteration;
  result.finished = done();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.t0).count();
  result.images = s.done_here * s.batch;
  result.images_per_second = result.seconds > 0 ? result.images / result.seconds : 0;
  result.ranks = s.comm.size();
  result.effective_batch = s.batch;
  result.allreduce_seconds = s.allreduce_seconds;
  result.wait_seconds = s.wait_seconds;
  result.compute_seconds = s.compute_seconds;
  result.peak_rss_bytes = memory_usage().peak_rss_bytes;
  for (const std::string& term : s.terms) result.last_losses.emplace_back(term, s.progress->running_mean(term));
  if (result.finished) result.weights = ex.output_dir / "weights.h5";
  if (result.finished && s.comm.is_root()) {
    WeightsFile weights;
    weights.tensors = parameter_tensors(s.params);
    weights.attributes = {{"config", ex.resolved_yaml}, {"iterations", std::to_string(s.iteration)}, {"weights", "last"}};
    if (s.average) {
      save_weights(ex.output_dir / "weights_last.h5", weights);
      weights.tensors = s.average->tensors();
      weights.attributes["weights"] = "average (solver.ema_decay " + std::to_string(ex.solver.ema_decay) + ")";
      s.log << "last iterate: " << (ex.output_dir / "weights_last.h5").string() << "\n";
    }
    save_weights(result.weights, weights);
    s.log << "final weights" << (s.average ? " (weight average)" : "") << ": " << result.weights.string() << "\n";
  }
  // After the weights: a run that says "finished" has them on disk.
  if (s.record) s.record->write(s.run_facts(result.finished ? "finished" : "stopped", result));
  // Every rank returns once rank 0's last checkpoint and the weights are on disk, so that what any rank does next
  // (a resume in this process, a look at the folder) finds them. A checkpoint inside the run needs no barrier of
  // its own: no rank gets past the next step's agreement before rank 0 has written it.
  s.comm.barrier();
  return result;
}

const datasets::UmdDataset& Trainer::data() const { return s_->data; }

std::vector<datasets::SampleRef> Trainer::order_of_epoch(int64_t epoch) const {
  Rng rng(s_->ex.seed * 1000003ULL + static_cast<uint64_t>(epoch) + 17);
  return datasets::epoch_order(s_->data, &rng);
}

std::vector<datasets::SampleRef> Trainer::shard() const {
  const State& s = *s_;
  const std::vector<datasets::SampleRef> order = order_of_epoch(epoch());
  std::vector<datasets::SampleRef> mine;
  for (int64_t q = s.position % s.per_epoch_images; q + s.batch <= s.per_epoch_images; q += s.batch)
    for (int64_t i = 0; i < s.ims; ++i) mine.push_back(order[static_cast<size_t>(q + s.comm.rank() * s.ims + i)]);
  return mine;
}

int64_t Trainer::epoch() const { return s_->position / s_->per_epoch_images; }
int64_t Trainer::position() const { return s_->position; }
bool Trainer::done() const { return s_->position >= s_->total_images; }
bool Trainer::stop_requested() const { return s_->stop_anywhere; }
int Trainer::images_per_step() const { return static_cast<int>(s_->ims); }
int64_t Trainer::iteration() const { return s_->iteration; }
int64_t Trainer::steps_this_run() const { return s_->done_here; }
int64_t Trainer::total() const { return s_->iteration + s_->steps_from(s_->position); }
int64_t Trainer::per_epoch() const { return s_->per_epoch_images / s_->batch; }
const Communicator& Trainer::comm() const { return s_->comm; }

TrainResult run_training(const Experiment& ex, const TrainOptions& options) {
  Trainer trainer(ex, options);
  trainer.start();
  StopSignalScope signals;
  // Every rank decides the same: the stop request is agreed in each step, stop_after counts the same iterations.
  const auto stopping = [&] {
    return trainer.stop_requested() || (options.stop_after > 0 && trainer.steps_this_run() >= options.stop_after);
  };
  while (!trainer.done() && !stopping()) {
    const int64_t epoch = trainer.epoch();
    // Over ranks every core trains: the decoding thread takes the time a rank waits for the slowest one
    // (with MPI's yield, set in DistributedSession) instead of the rank's own compute time.
    const int decode_nice = trainer.comm().size() > 1 ? 19 : 0;
    datasets::Prefetcher prefetcher(trainer.data(), trainer.shard(), ex.prefetch, 0, decode_nice);
    while (!trainer.done() && trainer.epoch() == epoch) {
      Trainer::Batch batch;
      try {
        for (int i = 0; i < trainer.images_per_step(); ++i) {
          std::optional<datasets::UmdSample> sample = prefetcher.next();
          if (!sample) break;  // this rank's share of the epoch ran short (frames skipped as bad)
          batch.images.push_back(std::move(*sample));
        }
      } catch (const std::exception& e) {
        batch.error = e.what();  // reported to every rank by the step
      }
      if (!trainer.step(std::move(batch))) break;  // the next epoch starts at its own position
      const int64_t it = trainer.iteration();
      const bool stop = stopping();
      if (it % ex.checkpoint_interval == 0 || trainer.done() || stop) trainer.checkpoint();
      if (options.after_iteration) options.after_iteration(it);
      if (stop) break;
    }
  }
  TrainResult result = trainer.finish();
  if (trainer.stop_requested() && trainer.comm().is_root())
    options_log(options) << "stopped by signal " << (train::stop_requested() ? stop_signal() : 0) << " at iteration "
                         << result.iterations << "; resume with --resume\n";
  return result;
}

}  // namespace affctx::train
