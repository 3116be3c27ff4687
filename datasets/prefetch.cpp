#include "datasets/prefetch.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <iostream>

namespace affctx::datasets {

std::vector<SampleRef> epoch_order(const UmdDataset& dataset, Rng* rng) {
  std::vector<SampleRef> order;
  const bool zoom = dataset.options().object_zoom > 1.f;
  for (size_t i = 0; i < dataset.size(); ++i) {
    order.push_back({i, false});
    if (dataset.options().flip) order.push_back({i, true});
    if (zoom) order.push_back({i, false, true});
    if (zoom && dataset.options().flip) order.push_back({i, true, true});
  }
  if (rng) {
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng->next() % i]);
  }
  return order;
}

Prefetcher::Prefetcher(const UmdDataset& dataset, std::vector<SampleRef> order, size_t capacity, size_t start,
                       int nice)
    : dataset_(dataset), order_(std::move(order)), capacity_(std::max<size_t>(1, capacity)), start_(start),
      nice_(nice) {
  worker_ = std::thread([this] { run(); });
}

Prefetcher::~Prefetcher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  worker_.join();
}

void Prefetcher::run() {
  // Linux keeps a nice value per thread: this lowers the decoding thread only. A refusal leaves it as it was.
  if (nice_ != 0) (void)::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), nice_);
  for (size_t position = start_; position < order_.size(); ++position) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return stop_ || ready_.size() < capacity_; });
      if (stop_) break;
    }
    const SampleRef ref = order_[position];
    try {
      UmdSample sample = dataset_.get(ref.index, ref.flip, ref.zoom);
      std::lock_guard<std::mutex> lock(mutex_);
      ready_.push_back(std::move(sample));
    } catch (const BadFrameError& e) {
      if (!dataset_.options().skip_bad) {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = std::current_exception();
        break;
      }
      std::cerr << "affctx: warning: skipping frame " << dataset_.frame(ref.index).id << ": " << e.what() << "\n";
      dataset_.record_bad_frame(e.what());
      std::lock_guard<std::mutex> lock(mutex_);
      ++skipped_;
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
      break;
    }
    changed_.notify_all();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  changed_.notify_all();
}

std::optional<UmdSample> Prefetcher::next() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !ready_.empty() || done_; });
  if (!ready_.empty()) {
    UmdSample sample = std::move(ready_.front());
    ready_.pop_front();
    lock.unlock();
    changed_.notify_all();
    return sample;
  }
  if (error_) std::rethrow_exception(error_);
  if (skipped_ > 0 && !summary_printed_) {
    summary_printed_ = true;
    std::cerr << "affctx: " << skipped_ << " frame(s) skipped this epoch; " << dataset_.bad_frame_summary() << "\n";
  }
  return std::nullopt;
}

size_t Prefetcher::skipped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return skipped_;
}

}  // namespace affctx::datasets
