// Feeding training without stalling it: the order of an epoch (seeded shuffle from a caller-owned Rng) and a
// Prefetcher that decodes that order ahead on one background thread into a bounded queue.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "core/random.h"
#include "datasets/umd_dataset.h"

namespace affctx::datasets {

// One item of an epoch: frame `index` of the dataset, mirrored when `flip`.
struct SampleRef {
  size_t index = 0;
  bool flip = false;
  bool zoom = false;  // zoomed onto the object (DatasetOptions::object_zoom)
};

// Every frame once, twice (plain and flipped) when the dataset's options say flip, and each of those also zoomed
// when they set object_zoom; shuffled with `rng` when it
// is given (a Fisher-Yates on raw engine output, so the order depends only on the Rng state), else in order.
std::vector<SampleRef> epoch_order(const UmdDataset& dataset, Rng* rng);

// Yields dataset.get(ref) for each ref of `order` from position `start` on, in that order, decoded ahead by a
// background thread holding at most `capacity` finished samples. With the dataset's skip_bad, a BadFrameError is
// a warning on stderr, the frame is skipped and recorded in the dataset's bad-frame summary (printed when the
// epoch ends); otherwise, and for any other error, next() rethrows it. The dataset must outlive the Prefetcher.
// A `nice` above 0 lowers the decoding thread's priority (Linux: setpriority on that thread), so that on a core the
// training thread also needs, the decoding runs in the time training leaves free (under MPI, while a rank waits
// for a slower one) instead of taking it from the training; a thread that falls behind still gets the core as
// soon as next() blocks on it.
class Prefetcher {
 public:
  Prefetcher(const UmdDataset& dataset, std::vector<SampleRef> order, size_t capacity = 8, size_t start = 0,
             int nice = 0);
  ~Prefetcher();  // stops and joins the thread
  Prefetcher(const Prefetcher&) = delete;
  Prefetcher& operator=(const Prefetcher&) = delete;

  // The next sample, or nullopt when the epoch is over.
  std::optional<UmdSample> next();
  // Frames skipped as bad so far in this epoch.
  size_t skipped() const;

 private:
  void run();

  const UmdDataset& dataset_;
  const std::vector<SampleRef> order_;
  const size_t capacity_;
  size_t start_;
  const int nice_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<UmdSample> ready_;
  bool done_ = false, stop_ = false, summary_printed_ = false;
  size_t skipped_ = 0;
  std::exception_ptr error_;
  std::thread worker_;
};

}  // namespace affctx::datasets
