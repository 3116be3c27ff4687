// The training loop of `affctx train`: SGD with the solver's schedule over one or more ranks (data parallel over MPI,
// train/distributed.h), checkpoints every N iterations and at the end (atomic, last K kept), a per-iteration loss
// CSV and a loss-curve PNG, progress on the terminal, and a clean stop on SIGINT/SIGTERM.
//
// An iteration takes solver.ims_per_batch images on every rank: an effective batch of ranks x ims_per_batch. The
// schedule is counted in images (the position): epoch e holds the images [e*S, (e+1)*S) of the run, S the samples
// per epoch, in the order order_of_epoch(e), a function of (seed, e) alone; iteration j of an epoch takes its
// images [j*B, (j+1)*B), rank r those from j*B + r*ims_per_batch on; the last S mod B images of an epoch are
// left out. Each image draws its randomness (scale jitter, RPN and RoI sampling, dropout) from an Rng seeded by
// (seed, its position), so that N ranks x 1 image and 1 process x N images compute the same iteration, and a
// resumed run, at the same or another number of ranks, continues where the checkpoint's position is.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "datasets/prefetch.h"
#include "datasets/umd_dataset.h"
#include "train/distributed.h"
#include "model/experiment.h"

namespace affctx::train {

struct TrainOptions {
  bool resume = false;
  int64_t stop_after = 0;    // > 0: stop (with a checkpoint) after this many iterations of this invocation
  std::ostream* log = nullptr;  // progress and messages; nullptr = std::cout
  // Called with the iteration number (1-based, counting those before a resume) after each iteration's update,
  // log row and checkpoint, on the training thread: lets tools and tests watch a run (memory, losses) in flight.
  std::function<void(int64_t iteration)> after_iteration;
  // The ranks that train together; nullptr = Communicator::world() (every rank of mpirun, or this process alone).
  const Communicator* comm = nullptr;
  // Test hooks, on every rank. before_step: the iteration about to run (1-based) and this rank's images of it,
  // before any forward pass (a test throws here, or puts a NaN into an image, on one rank). after_gradients: the
  // parameters with their gradients averaged over the ranks, before the SGD step.
  std::function<void(int64_t iteration, std::vector<datasets::UmdSample>& images)> before_step;
  std::function<void(int64_t iteration, const std::vector<NamedParameter>& params)> after_gradients;
  // The program's version, written into RUN/run.json as "affctx_version" (empty: left out).
  std::string program_version;
};

struct TrainResult {
  int64_t iterations = 0;       // total iterations done (including those before a resume)
  int64_t total_iterations = 0;  // of the schedule
  bool finished = false;        // the schedule ran to its end (not stopped by a signal or stop_after)
  double seconds = 0;           // wall time of this invocation
  double images_per_second = 0;  // over all ranks
  int64_t images = 0;            // trained on in this invocation, over all ranks
  int ranks = 1;
  int64_t effective_batch = 1;   // ranks x solver.ims_per_batch
  double allreduce_seconds = 0;  // this rank's time in the gradient allreduce, this invocation
  double wait_seconds = 0;       // this rank's time in each step's agreement: mostly waiting for the slowest rank
  double compute_seconds = 0;    // this rank's forward and backward time (the steps up to the agreement)
  int64_t peak_rss_bytes = 0;
  std::vector<std::pair<std::string, double>> last_losses;  // running means at the end
  std::filesystem::path weights;  // the exported final weights (only when finished)
};

// The training loop's parts, in the order run_training calls them (every rank calls each, in the same order):
//   Trainer t(ex, options)   the data, the model, the parameter rules, the optimiser, the schedule
//   t.start()                resume from the newest checkpoint (options.resume), or import pretrained weights;
//                            rank 0's parameters to every rank; then (rank 0) the loss log and the progress
//                            (an error of these two on any rank is agreed on: every rank throws a RanksAgreedError)
//   t.step(batch)            one iteration: forward and backward of this rank's images, the ranks' agreement (errors,
//                            NaN, short batches, stop requests), the gradient average, SGD step, log row, progress
//   t.checkpoint()           (rank 0) parameters, optimiser (and weight average) state, the position, atomically;
//                            every rank first checks that the replicas are bit-identical
//   t.finish()               the result, and at the schedule's end (rank 0) the exported weights; every rank
//                            returns once rank 0 has written its files
class Trainer {
 public:
  Trainer(const Experiment& experiment, const TrainOptions& options);
  ~Trainer();
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  // This rank's images of one iteration (images_per_step() of them), or the error that fetching them met.
  struct Batch {
    std::vector<datasets::UmdSample> images;
    std::string error;
  };

  void start();
  // One iteration. Returns false, having changed nothing, when some rank had fewer than images_per_step() images
  // (its share of the epoch ran short: frames skipped as bad); the position then moves to the next epoch. Throws
  // std::runtime_error on every rank, naming the rank that failed (when there are several), when a rank's images
  // could not be read, its forward or backward threw, a loss term is NaN or infinite (naming the term, the
  // iteration and the image), or the optimiser refuses the step; the last checkpoint stays.
  bool step(Batch batch);
  void checkpoint();
  TrainResult finish();

  const datasets::UmdDataset& data() const;
  std::vector<datasets::SampleRef> order_of_epoch(int64_t epoch) const;
  // This rank's images from the next iteration to the end of its epoch, in the order the iterations take them.
  std::vector<datasets::SampleRef> shard() const;
  int64_t epoch() const;           // of the next iteration
  int64_t position() const;        // images of the schedule done (over all ranks), counting epochs' left-out tails
  bool done() const;               // the schedule has run to its end
  bool stop_requested() const;     // SIGINT/SIGTERM reached some rank by the last iteration
  int images_per_step() const;     // this rank's images per iteration (solver.ims_per_batch)
  int64_t iteration() const;       // iterations done, counting those before a resume
  int64_t steps_this_run() const;  // iterations this Trainer did (not those before a resume)
  int64_t total() const;           // iterations of the schedule at this effective batch
  int64_t per_epoch() const;       // iterations per epoch at this effective batch
  const Communicator& comm() const;

 private:
  struct State;
  void set_up(const Experiment& experiment, const TrainOptions& options);  // the constructor's work, on each rank
  std::unique_ptr<State> s_;
};

// Runs (or resumes) the experiment into experiment.output_dir: the Trainer over the epochs, each rank's images
// decoded ahead by a Prefetcher, a checkpoint every checkpoint.interval iterations, at the end and on a stop
// (SIGINT / SIGTERM on any rank, options.stop_after). Throws std::runtime_error (on every rank) with the loss term
// and iteration when a loss becomes NaN or infinite; the last good checkpoint stays.
TrainResult run_training(const Experiment& experiment, const TrainOptions& options);

}  // namespace affctx::train
