// UmdDataset: one side (train or test) of a split of a UMD-format dataset, preprocessed on demand.
// Construction lists the frames and applies the split (no image is decoded); get(i, flip) reads, checks and
// preprocesses frame i, through the optional HDF5 cache. get() is const and safe to call from several threads.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "datasets/frame_index.h"
#include "datasets/frame_io.h"
#include "datasets/preprocess.h"
#include "datasets/split.h"
#include "datasets/umd_sample.h"

namespace affctx::datasets {

struct DatasetOptions {
  std::string root;  // the dataset folder (holding tools/), or a folder holding part-affordance-dataset/
  SplitOptions split;
  Side side = Side::kTrain;
  PreprocessOptions preprocess;
  bool flip = false;       // epochs hold every frame twice, plain and mirrored (the paper's x2 training set)
  // > 1: epochs also hold every frame zoomed onto its object by this factor (a window of the full-resolution frame,
  // zoom_window), so that small objects are also seen at the detail a zoomed second pass gives (eval.zoom)
  float object_zoom = 0;
  bool skip_bad = false;   // a bad frame is a warning and skipped (counted in bad_frame_summary()), not an error
  int expected_width = kUmdWidth;    // every file of a frame must have this size
  int expected_height = kUmdHeight;
  // Empty: no cache. Otherwise the HDF5 sample cache (datasets/cache.h) in this folder, shared by every process
  // that trains or evaluates with the same preprocessing: filled (once, one process at a time) at the first get()
  // or open_cache(), then read-only.
  std::string cache_dir;
  int cache_deflate = 1;   // the cache's compression (HDF5 shuffle + deflate level 1-9; 0 none) for what a fill writes
};

class SampleCache;

class UmdDataset {
 public:
  // Throws std::runtime_error for a missing root, a bad split file or split name, or (without skip_bad) a frame
  // with missing files.
  explicit UmdDataset(DatasetOptions options);
  ~UmdDataset();
  UmdDataset(const UmdDataset&) = delete;
  UmdDataset& operator=(const UmdDataset&) = delete;

  size_t size() const { return frames_.size(); }
  const FrameRecord& frame(size_t i) const { return frames_.at(i); }
  const std::vector<FrameRecord>& frames() const { return frames_; }
  const DatasetOptions& options() const { return options_; }
  const std::string& root() const { return root_; }

  // Frame i preprocessed, mirrored when `flip`. Throws BadFrameError naming the file when the frame is unusable
  // (missing/corrupt file, wrong size or type, no gt_label, no object pixels) whatever skip_bad says: skipping
  // is the caller's choice (the Prefetcher skips and calls record_bad_frame when skip_bad is set).
  // With `zoom`, the frame's window zoom_window(box, options().object_zoom) instead of the whole frame (its depth
  // normalised over the whole frame first, as inference does).
  UmdSample get(size_t i, bool flip = false, bool zoom = false) const;
  // The original-resolution label and ranks of frame i (mirrored when `flip`), for evaluation at full size.
  FullResolutionLabels full_resolution_labels(size_t i, bool flip = false) const;

  // Bad frames met so far (frames with missing files found at construction, and those reported by
  // record_bad_frame), and a summary "N bad frames skipped: ..." (empty when none).
  void record_bad_frame(const std::string& message) const;
  std::vector<std::string> bad_frames() const;
  std::string bad_frame_summary() const;

  // The text the cache is keyed by: everything that changes a preprocessed sample.
  std::string cache_key() const;
  // Opens the cache (options().cache_dir), filling it first with every sample of this side it lacks (the zoomed
  // ones too on the training side with object_zoom); get() does it on first use. Returns the cache file's path
  // (empty without a cache). Throws std::runtime_error naming the file when the cache cannot be made.
  std::string open_cache() const;

 private:
  UmdSample preprocess_frame(size_t i, bool zoom) const;
  std::string zoomed_id(const std::string& id) const;  // the cache's name of a zoomed sample
  std::string cache_id(size_t i, bool zoom) const;     // frame i's name in the cache
  std::string sources_stamp(size_t i) const;           // the stamp of frame i's four files

  DatasetOptions options_;
  std::string root_;
  std::vector<FrameRecord> frames_;
  mutable std::once_flag cache_once_;
  mutable std::unique_ptr<SampleCache> cache_;
  mutable std::mutex bad_mutex_;
  mutable std::vector<std::string> bad_frames_;
};

}  // namespace affctx::datasets
