// run_training on a tiny synthetic dataset: a resumed run repeats the uninterrupted one exactly, a NaN stops the
// run naming the loss term (or parameter) and iteration with the last good checkpoint intact, an interrupted
// checkpoint write costs nothing but that checkpoint, SIGTERM checkpoints and returns, and memory stays flat.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <limits>
#include <sstream>
#include <thread>

#include "layers/affcontext.h"
#include "temp_dir.h"
#include "tiny_run.h"
#include "model/checkpoint.h"
#include "train/memory.h"
#include "train/trainer.h"
#include "model/weights_io.h"

namespace affctx::train {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The tiny network is far too small to gain from threads, and on a loaded 2-core machine OpenMP's barriers cost
// more than its loops (measured: 20 images/s serial, 4 with two threads); the resume test keeps the default count
// because that is where determinism under threading has to hold.
class SerialOpenMp {
 public:
  SerialOpenMp() : before_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~SerialOpenMp() { omp_set_num_threads(before_); }

 private:
  int before_;
};

TrainResult train_quietly(const Experiment& ex, TrainOptions options = {}) {
  std::ostringstream sink;
  if (!options.log) options.log = &sink;
  return run_training(ex, options);
}

void expect_same_weights(const fs::path& a, const fs::path& b) {
  const WeightsFile wa = read_weights(a), wb = read_weights(b);
  ASSERT_EQ(wa.tensors.size(), wb.tensors.size());
  for (size_t i = 0; i < wa.tensors.size(); ++i) {
    const auto& [name, ta] = wa.tensors[i];
    const Tensor& tb = wb.tensors[i].second;
    ASSERT_EQ(name, wb.tensors[i].first);
    ASSERT_EQ(ta.numel(), tb.numel()) << name;
    int64_t differing = 0;
    for (int64_t k = 0; k < ta.numel(); ++k) differing += ta[k] != tb[k];
    EXPECT_EQ(differing, 0) << name;
  }
}

// Data order, sampling and dropout RNGs, momentum and the schedule all travel through a checkpoint: stopping at
// iteration 7 (mid-epoch) and 16 (an epoch boundary, where the lr steps) and resuming gives the same rows and the
// same final weights as running 24 iterations straight. The comparison is exact: OpenMP loops here use static
// schedules and per-thread partial sums combined in a fixed order, so equal thread counts give equal bits.
TEST(Trainer, ResumedRunGivesExactlyTheLossesOfAnUninterruptedOne) {
  TempDir dir;
  // 16 training frames: lr steps at 16. The scale jitter draws from the training RNG and the weight average lives
  // in the checkpoints' optimizer group: resume restores both.
  const std::vector<std::string> schedule{"solver.lr_step_epochs=1", "data.scale_jitter=[0.8, 1.25]",
                                          "solver.ema_decay=0.9"};
  const Experiment straight = tiny_experiment(dir / "straight", 24, schedule);
  const Experiment pieces = tiny_experiment(dir / "pieces", 24, schedule);

  const TrainResult whole = train_quietly(straight);
  ASSERT_TRUE(whole.finished);
  EXPECT_EQ(whole.iterations, 24);
  EXPECT_EQ(whole.total_iterations, 24);

  TrainOptions first;
  first.stop_after = 7;
  const TrainResult a = train_quietly(pieces, first);
  EXPECT_FALSE(a.finished);
  EXPECT_EQ(a.iterations, 7);
  EXPECT_TRUE(fs::exists(CheckpointDir(pieces.output_dir).path_for(7)));
  EXPECT_FALSE(fs::exists(pieces.output_dir / "weights.h5"));  // only a finished run exports

  std::ostringstream resumed_log;
  TrainOptions second;
  second.resume = true;
  second.stop_after = 9;
  second.log = &resumed_log;
  const TrainResult b = train_quietly(pieces, second);
  EXPECT_EQ(b.iterations, 16);
  EXPECT_TRUE(contains(resumed_log.str(), "resuming from")) << resumed_log.str();
  EXPECT_TRUE(contains(resumed_log.str(), "(iteration 7, image 7 of the schedule)")) << resumed_log.str();

  TrainOptions third;
  third.resume = true;
  const TrainResult c = train_quietly(pieces, third);
  ASSERT_TRUE(c.finished);
  EXPECT_EQ(c.iterations, 24);

  const auto rows_straight = loss_rows(straight.output_dir / "loss.csv");
  const auto rows_pieces = loss_rows(pieces.output_dir / "loss.csv");
  ASSERT_EQ(rows_straight.size(), 24u);
  ASSERT_EQ(rows_pieces.size(), 24u);
  for (size_t i = 0; i < rows_straight.size(); ++i) EXPECT_EQ(rows_pieces[i], rows_straight[i]) << "row " << i + 1;
  // The schedule did step (so the test crossed it): warm-up, base rate, then a tenth of it.
  EXPECT_LT(rows_straight[0].back(), rows_straight[10].back());
  EXPECT_NEAR(rows_straight[20].back(), 0.1 * rows_straight[10].back(), 1e-12);
  expect_same_weights(straight.output_dir / "weights.h5", pieces.output_dir / "weights.h5");
  expect_same_weights(straight.output_dir / "weights_last.h5", pieces.output_dir / "weights_last.h5");
  // weights.h5 is the average, not the last iterate.
  const WeightsFile averaged = read_weights(straight.output_dir / "weights.h5");
  const WeightsFile last = read_weights(straight.output_dir / "weights_last.h5");
  EXPECT_EQ(averaged.attributes.at("weights").rfind("average", 0), 0u);
  EXPECT_EQ(last.attributes.at("weights"), "last");
  ASSERT_EQ(averaged.tensors.size(), last.tensors.size());
  double differ = 0;
  for (size_t i = 0; i < last.tensors.size(); ++i)
    for (int64_t k = 0; k < last.tensors[i].second.numel(); ++k)
      differ = std::max(differ, std::abs(double(averaged.tensors[i].second[k]) - last.tensors[i].second[k]));
  EXPECT_GT(differ, 0.0);
}

TEST(Trainer, FrozenParametersStayAsInitialisedAndAreWarnedAboutWithoutPretrainedWeights) {
  SerialOpenMp serial;
  TempDir dir;
  const Experiment ex = tiny_experiment(dir / "run", 3, {"solver.lr_mult.backbone.conv1_*=0"});
  std::ostringstream log;
  TrainOptions options;
  options.log = &log;
  const TrainResult r = run_training(ex, options);
  ASSERT_TRUE(r.finished);
  // The rules and what they decide come first in the log; then the warning names each frozen random tensor.
  EXPECT_NE(log.str().find("solver.lr_mult.backbone.conv1_* = 0"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("warning: 4 frozen parameters (lr_mult 0) were not loaded from pretrained weights"),
            std::string::npos) << log.str();
  EXPECT_NE(log.str().find("backbone.conv1_2.bias"), std::string::npos) << log.str();
  // Frozen means frozen: conv1 ends as it was initialised, conv2 (lr_mult 1 in base_cpu) does not.
  Rng rng(ex.seed);
  const AffContext initial(ex.model, rng);
  const WeightsFile trained = read_weights(r.weights);
  auto value = [&](const std::string& name) {
    for (const auto& [n, t] : trained.tensors)
      if (n == name) return t;
    ADD_FAILURE() << name;
    return Tensor();
  };
  for (const auto& [name, p] : initial.named_parameters()) {
    if (name != "backbone.conv1_1.weight" && name != "backbone.conv2_1.weight") continue;
    const Tensor t = value(name);
    int64_t moved = 0;
    for (int64_t i = 0; i < t.numel(); ++i) moved += t.data()[i] != p.value().data()[i];
    if (name == "backbone.conv1_1.weight") EXPECT_EQ(moved, 0) << name;
    else EXPECT_GT(moved, 0) << name;
  }
}

TEST(Trainer, ThePublicCodesOptionsTrain) {
  // mask_outside_box: ignore, attention_softmax: code, grouped mask deconvolutions (the public code's forms).
  SerialOpenMp serial;
  TempDir dir;
  const Experiment ex = tiny_experiment(dir / "run", 4, {"model.mask_outside_box=ignore", "model.attention_softmax=code",
                                                         "model.mask_deconv=grouped",
                                                         "solver.decay_mult={detection.fc6.bias: 1}"});
  const TrainResult r = train_quietly(ex);
  ASSERT_TRUE(r.finished);
  for (const auto& [term, value] : r.last_losses) EXPECT_TRUE(std::isfinite(value)) << term;
  // The grouped deconvolutions are channel-wise: one 4x4 filter per channel (16 -> 16, 16 -> 8, 8 -> 8).
  for (const auto& [name, t] : read_weights(r.weights).tensors) {
    if (name == "mask.deconv1.weight") EXPECT_EQ(t.shape(), (Shape{16, 1, 4, 4}));
    if (name == "mask.deconv2.weight") EXPECT_EQ(t.shape(), (Shape{16, 1, 4, 4}));
    if (name == "mask.deconv3.weight") EXPECT_EQ(t.shape(), (Shape{8, 1, 2, 2}));
  }
}

TEST(Trainer, WritesTheResolvedConfigTheCurveAndTheFinalWeights) {
  SerialOpenMp serial;
  TempDir dir;
  const Experiment ex = tiny_experiment(dir / "run", 6, {"checkpoint.interval=2", "checkpoint.keep_last=2"});
  const TrainResult r = train_quietly(ex);
  ASSERT_TRUE(r.finished);
  EXPECT_GT(r.images_per_second, 0);
  EXPECT_GT(r.peak_rss_bytes, 0);
  // The resolved config reproduces the experiment.
  const Experiment again = load_experiment(ex.output_dir / "config.yaml");
  EXPECT_EQ(again.resolved_yaml, ex.resolved_yaml);
  EXPECT_TRUE(fs::exists(ex.output_dir / "loss.png"));
  // keep_last 2 of the checkpoints at 2, 4, 6; each carries the resolved config.
  const std::vector<fs::path> kept = CheckpointDir(ex.output_dir).list();
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0].filename(), "ckpt_00000004.h5");
  EXPECT_EQ(kept[1].filename(), "ckpt_00000006.h5");
  const Checkpoint last = CheckpointDir::load(kept[1]);
  EXPECT_EQ(last.iteration, 6);
  EXPECT_EQ(last.metadata.at("config"), ex.resolved_yaml);
  EXPECT_FALSE(last.optimizer.empty());
  EXPECT_EQ(last.metadata.at("position"), std::to_string(last.iteration));  // one image per iteration
  // The exported weights are those of the last checkpoint.
  expect_same_weights(r.weights, kept[1]);
  // Loss terms of the variant in the CSV, in order.
  const LossTable table = read_loss_log(ex.output_dir / "loss.csv");
  EXPECT_EQ(table.terms,
            (std::vector<std::string>{"rpn_cls", "rpn_bbox", "cls", "bbox", "attribute", "mask", "total", "grad_norm"}));
  for (size_t t = 0; t < table.terms.size(); ++t)
    for (double v : table.values[t]) EXPECT_TRUE(std::isfinite(v)) << table.terms[t];
}

bool all_finite(const NamedTensors& tensors) {
  for (const auto& [name, t] : tensors)
    for (int64_t k = 0; k < t.numel(); ++k)
      if (!std::isfinite(t[k])) return false;
  return true;
}

// A learning rate of 10 without clipping or warm-up blows the network up within a few iterations.
TEST(Trainer, NanOrInfStopsTheRunNamingTheTermAndIterationAndKeepsTheLastGoodCheckpoint) {
  SerialOpenMp serial;
  TempDir dir;
  const Experiment ex = tiny_experiment(dir / "run", 200,
                                        {"solver.lr=10", "solver.momentum=0.99", "solver.clip_grad_norm=0",
                                         "solver.warmup_iterations=0", "checkpoint.interval=1",
                                         "checkpoint.keep_last=2"});
  const std::string error = error_of<std::runtime_error>([&] { train_quietly(ex); });
  std::cout << "NaN stop: " << error << "\n";
  // Either a loss term became NaN/inf, or a gradient did (named by its parameter) before any weight was touched.
  const bool names_term = contains(error, "loss term '");
  const bool names_parameter = contains(error, "gradient of '");
  EXPECT_TRUE(names_term || names_parameter) << error;
  EXPECT_TRUE(contains(error, "NaN") || contains(error, "infinite") || contains(error, "not finite")) << error;
  const size_t at = error.find("iteration ");
  ASSERT_NE(at, std::string::npos) << error;
  const int64_t failed_at = std::stoll(error.substr(at + 10));
  EXPECT_GE(failed_at, 1);
  EXPECT_LT(failed_at, 200);
  EXPECT_TRUE(contains(error, (ex.output_dir / "checkpoints").string())) << error;

  // The last checkpoint written is of the iteration before the failure, reads completely and holds finite weights,
  // so --resume (with a saner rate) can go on from it.
  if (failed_at > 1) {
    std::ostringstream warnings;
    const std::optional<Checkpoint> last = CheckpointDir(ex.output_dir).load_latest(&warnings);
    ASSERT_TRUE(last.has_value());
    EXPECT_EQ(last->iteration, failed_at - 1);
    EXPECT_TRUE(warnings.str().empty()) << warnings.str();
    EXPECT_TRUE(all_finite(last->tensors)) << "the last checkpoint before the failure holds non-finite weights";
    EXPECT_TRUE(all_finite(last->optimizer));
  }
  EXPECT_FALSE(fs::exists(ex.output_dir / "weights.h5"));
}

// A NaN in the forward pass (injected into one weight of the mask branch of a checkpoint, as a corrupted file or a
// bad hand edit would) is caught at the loss: the error names the mask term, not the total, and the iteration.
TEST(Trainer, NanLossNamesTheFirstNonFiniteTermAndTheIteration) {
  SerialOpenMp serial;
  TempDir dir;
  const Experiment ex = tiny_experiment(dir / "run", 6);
  TrainOptions first;
  first.stop_after = 2;
  train_quietly(ex, first);
  CheckpointDir checkpoints(ex.output_dir);
  Checkpoint poisoned = CheckpointDir::load(checkpoints.path_for(2));
  // The mask branch's prediction layer: no ReLU after it can swallow the NaN.
  Tensor* classifier = nullptr;
  for (auto& [name, tensor] : poisoned.tensors)
    if (name == "mask.classifier.weight") classifier = &tensor;
  ASSERT_NE(classifier, nullptr);
  Tensor copy = classifier->clone();
  copy[0] = std::numeric_limits<float>::quiet_NaN();
  *classifier = copy;
  checkpoints.save(2, poisoned.tensors, poisoned.optimizer, poisoned.metadata);

  TrainOptions resume;
  resume.resume = true;
  const std::string error = error_of<std::runtime_error>([&] { train_quietly(ex, resume); });
  EXPECT_TRUE(contains(error, "loss term 'mask' is NaN at iteration 3")) << error;
  EXPECT_TRUE(contains(error, "(image ")) << error;
  // Nothing was written over the checkpoint the run started from.
  EXPECT_EQ(CheckpointDir(ex.output_dir).list().back(), checkpoints.path_for(2));
  EXPECT_EQ(loss_rows(ex.output_dir / "loss.csv").size(), 2u);
}

// A checkpoint write cut short leaves either a stray temporary file (the process died before the rename) or, on
// a file system without atomic rename, a truncated newest file; either way the previous checkpoint is used.
TEST(Trainer, InterruptedCheckpointWriteLeavesThePreviousOneAndResumeUsesIt) {
  SerialOpenMp serial;
  TempDir dir;
  const std::vector<std::string> every_two{"checkpoint.interval=2", "checkpoint.keep_last=3"};
  const Experiment straight = tiny_experiment(dir / "straight", 8, every_two);
  const Experiment crashed = tiny_experiment(dir / "crashed", 8, every_two);
  ASSERT_TRUE(train_quietly(straight).finished);

  for (const bool truncated : {false, true}) {
    SCOPED_TRACE(truncated ? "truncated newest checkpoint" : "stray temporary file");
    fs::remove_all(crashed.output_dir);
    TrainOptions part;
    part.stop_after = 6;
    train_quietly(crashed, part);  // checkpoints 2, 4, 6; loss rows 1..6
    const CheckpointDir checkpoints(crashed.output_dir, 3);
    const fs::path newest = checkpoints.path_for(6);
    ASSERT_TRUE(fs::exists(newest));
    const std::string bytes = read_text(newest);
    if (truncated) {
      write_text(newest, bytes.substr(0, bytes.size() / 2));
    } else {
      fs::remove(newest);
      write_text(newest.string() + ".tmp.99999", bytes.substr(0, bytes.size() / 3));
    }
    EXPECT_EQ(checkpoints.list().size(), 2u + truncated);  // the temporary file is never listed

    std::ostringstream log;
    TrainOptions resume;
    resume.resume = true;
    resume.log = &log;
    const TrainResult r = train_quietly(crashed, resume);
    ASSERT_TRUE(r.finished);
    EXPECT_TRUE(contains(log.str(), "resuming from " + checkpoints.path_for(4).string())) << log.str();
    if (truncated) {
      EXPECT_TRUE(contains(log.str(), "skipping unreadable checkpoint")) << log.str();
      EXPECT_TRUE(contains(log.str(), newest.string())) << log.str();
    }
    // Rows 5 and 6 of the crashed run were dropped and redone: the log equals the uninterrupted run's.
    EXPECT_EQ(loss_rows(crashed.output_dir / "loss.csv"), loss_rows(straight.output_dir / "loss.csv"));
    expect_same_weights(crashed.output_dir / "weights.h5", straight.output_dir / "weights.h5");
    // The redone checkpoint 6 replaced the broken one and reads.
    EXPECT_EQ(CheckpointDir::load(newest).iteration, 6);
  }
}

// Complete rows in a loss log that may be being written (the header and a partial last line do not count).
size_t loss_rows_written(const fs::path& csv) {
  const std::string text = read_text(csv);
  const size_t lines = static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
  return lines > 0 ? lines - 1 : 0;
}

// Counts SIGTERMs that arrive outside the trainer's scope, so a late signal cannot kill the test program.
std::atomic<int> stray_signals{0};
void count_stray_signal(int) { stray_signals.fetch_add(1); }

TEST(Trainer, SigtermWritesACheckpointAndReturnsThenResumeContinues) {
  SerialOpenMp serial;
  TempDir dir;
  const Experiment ex = tiny_experiment(dir / "run", 400);
  struct sigaction safe {}, before {};
  safe.sa_handler = count_stray_signal;
  sigemptyset(&safe.sa_mask);
  ASSERT_EQ(sigaction(SIGTERM, &safe, &before), 0);

  // A watcher raises SIGTERM (as `kill` or a scheduler would) once the loss log shows three iterations.
  std::atomic<bool> training_over{false};
  std::thread watcher([&] {
    const fs::path csv = ex.output_dir / "loss.csv";
    while (!training_over.load()) {
      if (fs::exists(csv) && loss_rows_written(csv) >= 3) {
        std::raise(SIGTERM);
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  std::ostringstream log;
  TrainOptions options;
  options.log = &log;
  TrainResult r;
  try {
    r = run_training(ex, options);
  } catch (...) {
    training_over = true;
    watcher.join();
    sigaction(SIGTERM, &before, nullptr);
    throw;
  }
  training_over = true;
  watcher.join();
  sigaction(SIGTERM, &before, nullptr);

  EXPECT_EQ(stray_signals.load(), 0);
  EXPECT_FALSE(r.finished);
  EXPECT_GE(r.iterations, 3);
  EXPECT_LT(r.iterations, 400);
  EXPECT_TRUE(contains(log.str(), "stopped by signal " + std::to_string(SIGTERM))) << log.str();
  const CheckpointDir checkpoints(ex.output_dir);
  const std::optional<Checkpoint> saved = checkpoints.load_latest(nullptr);
  ASSERT_TRUE(saved.has_value());
  EXPECT_EQ(saved->iteration, r.iterations);  // the checkpoint is of the iteration the run stopped at
  EXPECT_EQ(loss_rows(ex.output_dir / "loss.csv").size(), static_cast<size_t>(r.iterations));
  EXPECT_FALSE(fs::exists(ex.output_dir / "weights.h5"));

  // --resume continues from there, with a shorter schedule so the test stays quick.
  const Experiment shorter = tiny_experiment(dir / "run", r.iterations + 3);
  TrainOptions resume;
  resume.resume = true;
  const TrainResult rest = train_quietly(shorter, resume);
  EXPECT_TRUE(rest.finished);
  EXPECT_EQ(rest.iterations, r.iterations + 3);
  const auto rows = loss_rows(ex.output_dir / "loss.csv");
  ASSERT_EQ(rows.size(), static_cast<size_t>(r.iterations + 3));
  for (size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i][0], static_cast<double>(i + 1));
  EXPECT_TRUE(fs::exists(ex.output_dir / "weights.h5"));
}

// Resident memory after iteration 500 is at most 5% above that after iteration 50: no tensor, graph node or prefetched
// sample outlives its iteration (the tiny set's 16-image epochs also restart the prefetcher 30 times). Both readings
// follow a checkpoint (every 25 iterations), so the one-time allocations of HDF5 and of the loss plot are in both;
// the allocator is tuned as affctx's main() tunes it.
TEST(Trainer, ResidentMemoryStaysFlatFromIteration50To500) {
  SerialOpenMp serial;
  TempDir dir;
  tune_allocator_for_training();
  const Experiment ex = tiny_experiment(dir / "run", 500, {"checkpoint.interval=25"});
  int64_t rss_50 = 0, rss_500 = 0;
  TrainOptions options;
  options.after_iteration = [&](int64_t iteration) {
    if (iteration == 50) rss_50 = memory_usage().rss_bytes;
    if (iteration == 500) rss_500 = memory_usage().rss_bytes;
  };
  const auto t0 = std::chrono::steady_clock::now();
  const TrainResult r = train_quietly(ex, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r.finished);
  ASSERT_GT(rss_50, 0);
  ASSERT_GT(rss_500, 0);
  const double change = static_cast<double>(rss_500 - rss_50) / static_cast<double>(rss_50);
  std::cout << "memory: RSS " << rss_50 / 1024 << " KiB after iteration 50, " << rss_500 / 1024
            << " KiB after 500 (" << 100 * change << "%), 500 iterations in " << seconds << " s\n";
  // A leak shows as growth. Memory may also fall (ThreadSanitizer's allocator, which replaces glibc's and ignores
  // tune_allocator_for_training, gave back 5% of it between the two readings): that is no leak.
  EXPECT_LT(change, 0.05);
}

}  // namespace
}  // namespace affctx::train
