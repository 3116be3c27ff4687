// An on-disk cache of preprocessed samples in one HDF5 file per preprocessing setting: the file name carries a
// hash of the key text (dataset root, sizes, depth mode...) and the file stores the key itself, so a changed
// setting never reads another setting's samples. Each sample is a group holding its arrays (shuffle + deflate
// compressed) and a stamp of its source files (sizes and modification times).
//
// Many processes share one file (the ranks of a training, trainings side by side): it is filled once, then opened
// read-only by all. A fill is one process at a time (an exclusive lock on <file>.lock; the others wait, saying
// so): it writes a new file, <file>.filling, with the entries of the old one and the missing ones, and renames it
// into place, so the cache file is always complete and readers of the old file keep reading it. A fill that was
// killed leaves only <file>.filling, which the next fill notices (a message) and replaces. Thread-safe (all HDF5
// calls hold hdf5_mutex()).
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "datasets/umd_sample.h"

namespace affctx::datasets {

// One sample the cache must hold: its id, the stamp of its sources, and how to make it. make() gives nullopt for
// a sample that cannot be made from its sources (a bad frame): the cache remembers that (load() gives nullopt),
// so the fill is not tried again for it until its sources change.
struct CacheEntry {
  std::string id;
  std::string stamp;
  std::function<std::optional<UmdSample>()> make;
};

struct CacheOptions {
  int deflate_level = 1;  // 0: stored uncompressed (the shuffle filter goes with deflate)
  int fill_threads = 0;   // samples made at once in a fill; 0: one per core
  std::ostream* messages = nullptr;  // waiting, filling, rebuilding (nullptr: std::cerr)
};

class SampleCache {
 public:
  // Opens <dir>/umd_<hash of key>.h5 read-only, after filling it when it lacks one of `needed` (an entry whose
  // stamp differs counts as missing). A damaged file or one that holds another key is rebuilt, with a warning.
  // Throws std::runtime_error naming the file when it cannot be made (a make() that throws fails the fill, and
  // the file stays as it was).
  SampleCache(const std::string& dir, const std::string& key, const std::vector<CacheEntry>& needed,
              const CacheOptions& options = {});
  ~SampleCache();
  SampleCache(const SampleCache&) = delete;
  SampleCache& operator=(const SampleCache&) = delete;

  // The cached sample of `id` when present and made from sources with this stamp.
  std::optional<UmdSample> load(const std::string& id, const std::string& stamp) const;

  const std::string& path() const { return path_; }
  size_t filled() const { return filled_; }  // samples this object's fill made (0: the file held them all)

 private:
  std::string path_;
  int64_t file_ = -1;  // hid_t
  size_t filled_ = 0;
};

// A stamp of the files a sample is made from: their sizes and modification times.
std::string source_stamp(const std::vector<std::string>& files);

}  // namespace affctx::datasets
