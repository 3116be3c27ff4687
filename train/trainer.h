// The training loop of `affctx train`: one image per iteration (the paper's batch), SGD with the solver's
// schedule, checkpoints every N iterations and at the end (atomic, last K kept), a per-iteration loss CSV and a
// loss-curve PNG, progress on the terminal, and a clean stop on SIGINT/SIGTERM. A resumed run continues from the
// newest readable checkpoint and gives the same losses as an uninterrupted one: the data order of every epoch is
// a function of (seed, epoch), and the sampling RNG's state travels in the checkpoint.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "datasets/prefetch.h"
#include "datasets/umd_dataset.h"
#include "train/experiment.h"

namespace affctx::train {

struct TrainOptions {
  bool resume = false;
  int64_t stop_after = 0;    // > 0: stop (with a checkpoint) after this many iterations of this invocation
  std::ostream* log = nullptr;  // progress and messages; nullptr = std::cout
  // Called with the iteration number (1-based, counting those before a resume) after each iteration's update,
  // log row and checkpoint, on the training thread: lets tools and tests watch a run (memory, losses) in flight.
  std::function<void(int64_t iteration)> after_iteration;
};

struct TrainResult {
  int64_t iterations = 0;       // total iterations done (including those before a resume)
  int64_t total_iterations = 0;  // of the schedule
  bool finished = false;        // the schedule ran to its end (not stopped by a signal or stop_after)
  double seconds = 0;           // wall time of this invocation
  double images_per_second = 0;
  int64_t peak_rss_bytes = 0;
  std::vector<std::pair<std::string, double>> last_losses;  // running means at the end
  std::filesystem::path weights;  // the exported final weights (only when finished)
};

// The training loop's parts, in the order run_training calls them:
//   Trainer t(ex, options)   the data, the model, the parameter rules, the optimiser, the schedule
//   t.start()                resume from the newest checkpoint (options.resume), or import pretrained weights;
//                            then the loss log and the progress
//   t.step(sample)           one iteration: forward, loss check, backward, SGD step, log row, progress
//   t.checkpoint()           parameters, optimiser (and weight average) state, the sampling RNG, atomically
//   t.finish()               the result, and at the schedule's end the exported weights
// The data order of an epoch is order_of_epoch(epoch), a function of (seed, epoch) alone.
class Trainer {
 public:
  Trainer(const Experiment& experiment, const TrainOptions& options);
  ~Trainer();
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  void start();
  // Throws std::runtime_error naming the term, the iteration and the image when a loss is NaN or infinite, or
  // when the optimiser refuses the step; the last checkpoint stays.
  void step(datasets::UmdSample sample);
  void checkpoint();
  TrainResult finish();
  // An epoch that ran short (frames skipped as bad): the iterations continue at the start of `epoch`, where its
  // learning rate and data order are.
  void skip_to_epoch(int64_t epoch);

  const datasets::UmdDataset& data() const;
  std::vector<datasets::SampleRef> order_of_epoch(int64_t epoch) const;
  int64_t iteration() const;   // iterations done, counting those before a resume
  int64_t steps_this_run() const;  // iterations this Trainer did (not those before a resume)
  int64_t total() const;       // of the schedule
  int64_t per_epoch() const;   // samples (iterations) per epoch

 private:
  struct State;
  std::unique_ptr<State> s_;
};

// Runs (or resumes) the experiment into experiment.output_dir: the Trainer over the epochs, a checkpoint every
// checkpoint.interval iterations, at the end and on a stop (SIGINT / SIGTERM, options.stop_after). Throws
// std::runtime_error with the loss term and iteration when a loss becomes NaN or infinite; the last good
// checkpoint stays.
TrainResult run_training(const Experiment& experiment, const TrainOptions& options);

}  // namespace affctx::train
