// An on-disk cache of preprocessed samples in one HDF5 file per preprocessing setting: the file name carries a
// hash of the key text (dataset root, sizes, depth mode...) and the file stores the key itself, so a changed
// setting never reads another setting's samples. Each frame is a group holding its unflipped sample and a stamp
// of its source files (sizes and modification times); a frame whose files changed is recomputed.
// Thread-safe (all HDF5 calls hold hdf5_mutex()); one process at a time per cache file.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "datasets/umd_sample.h"

namespace affctx::datasets {

// The cache file exists and is HDF5 but cannot be opened, typically because another process holds it.
class CacheBusyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SampleCache {
 public:
  // Opens (or creates, atomically) <dir>/umd_<hash of key>.h5. A damaged file or one that holds another key is
  // replaced, with a warning on stderr; a sound one that will not open (held by another process) throws
  // CacheBusyError. Throws std::runtime_error naming the file when it cannot be made.
  SampleCache(const std::string& dir, const std::string& key);
  ~SampleCache();
  SampleCache(const SampleCache&) = delete;
  SampleCache& operator=(const SampleCache&) = delete;

  // The cached sample of `id` when present, complete and made from sources with this stamp.
  std::optional<UmdSample> load(const std::string& id, const std::string& stamp) const;
  // Stores an unflipped sample (replacing an older entry of the same id) and flushes the file.
  void store(const UmdSample& sample, const std::string& stamp);

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int64_t file_ = -1;  // hid_t
};

// A stamp of the files a sample is made from: their sizes and modification times.
std::string source_stamp(const std::vector<std::string>& files);

}  // namespace affctx::datasets
