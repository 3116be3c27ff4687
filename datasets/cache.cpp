#include "datasets/cache.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <set>
#include <stdexcept>

#include <hdf5.h>

#include "core/atomic_file.h"
#include "datasets/hdf5_file.h"
#include "datasets/hdf5_lock.h"

namespace affctx::datasets {

namespace {

namespace fs = std::filesystem;

constexpr const char* kKeyAttribute = "affctx_cache_key";

uint64_t fnv1a(const std::string& text) {
  uint64_t hash = 1469598103934665603ull;
  for (unsigned char c : text) hash = (hash ^ c) * 1099511628211ull;
  return hash;
}

void write_string_attribute(hid_t object, const char* name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<size_t>(1, value.size()));
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  const herr_t status = attr < 0 ? -1 : H5Awrite(attr, type, value.data());
  if (attr >= 0) H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
  if (status < 0) throw std::runtime_error(std::string("cannot write HDF5 attribute ") + name);
}

// A dataset of one chunk (the whole array), shuffled and deflated at `level` (0: contiguous, uncompressed).
void write_dataset(hid_t group, const char* name, hid_t type, std::vector<hsize_t> dims, const void* data, int level) {
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
  if (level > 0) {
    H5Pset_chunk(plist, static_cast<int>(dims.size()), dims.data());
    H5Pset_shuffle(plist);
    H5Pset_deflate(plist, static_cast<unsigned>(level));
  }
  const hid_t set = H5Dcreate2(group, name, type, space, H5P_DEFAULT, plist, H5P_DEFAULT);
  const herr_t status = set < 0 ? -1 : H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  if (set >= 0) H5Dclose(set);
  H5Pclose(plist);
  H5Sclose(space);
  if (status < 0) throw std::runtime_error(std::string("cannot write HDF5 dataset ") + name);
}

// Reads a dataset of known element type; returns its dims (empty on failure).
std::vector<hsize_t> dataset_dims(hid_t group, const char* name) {
  if (H5Lexists(group, name, H5P_DEFAULT) <= 0) return {};
  const hid_t set = H5Dopen2(group, name, H5P_DEFAULT);
  if (set < 0) return {};
  const hid_t space = H5Dget_space(set);
  std::vector<hsize_t> dims(std::max(0, H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Sclose(space);
  H5Dclose(set);
  return dims;
}

bool read_dataset(hid_t group, const char* name, hid_t type, void* data) {
  const hid_t set = H5Dopen2(group, name, H5P_DEFAULT);
  if (set < 0) return false;
  const herr_t status = H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  H5Dclose(set);
  return status >= 0;
}

// Scalars of a sample, stored as one double vector: box (4), attributes (7), scale, original w, h, category.
constexpr int kMetaSize = 4 + 7 + 4;

std::ostream& messages_of(const CacheOptions& options) { return options.messages ? *options.messages : std::cerr; }

// The cache file read-only when it is HDF5 and holds `key`; -1 otherwise (with the reason in *why).
hid_t open_readonly(const std::string& path, const std::string& key, std::string* why) {
  if (!fs::exists(path)) {
    *why = "absent";
    return -1;
  }
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) {
    *why = "unreadable";
    return -1;
  }
  if (read_string_attribute(file, kKeyAttribute) != key) {
    H5Fclose(file);
    *why = "made with other settings";
    return -1;
  }
  return file;
}

// The entries of `needed` that `file` lacks (absent, or made from other sources).
std::vector<size_t> missing_entries(hid_t file, const std::vector<CacheEntry>& needed) {
  std::vector<size_t> missing;
  for (size_t k = 0; k < needed.size(); ++k) {
    bool present = false;
    if (H5Lexists(file, needed[k].id.c_str(), H5P_DEFAULT) > 0) {
      const hid_t group = H5Gopen2(file, needed[k].id.c_str(), H5P_DEFAULT);
      if (group >= 0) {
        present = read_string_attribute(group, "stamp") == needed[k].stamp &&
                  (!dataset_dims(group, "meta").empty() || H5Aexists(group, "unusable") > 0);
        H5Gclose(group);
      }
    }
    if (!present) missing.push_back(k);
  }
  return missing;
}

std::vector<std::string> group_names(hid_t file) {
  H5G_info_t info;
  std::vector<std::string> names;
  if (H5Gget_info(file, &info) < 0) return names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t n = H5Lget_name_by_idx(file, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (n <= 0) continue;
    std::string name(static_cast<size_t>(n), '\0');
    H5Lget_name_by_idx(file, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size() + 1, H5P_DEFAULT);
    names.push_back(name);
  }
  return names;
}

void store_sample(hid_t file, const std::string& path, const UmdSample& sample, const std::string& stamp, int level) {
  if (sample.flipped) throw std::invalid_argument("SampleCache: the cache holds unflipped samples");
  const hid_t group = H5Gcreate2(file, sample.id.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (group < 0) throw std::runtime_error("'" + path + "': cannot add " + sample.id + " to the cache");
  try {
    const hsize_t h = sample.height(), w = sample.width();
    write_string_attribute(group, "stamp", stamp);
    write_string_attribute(group, "category", sample.category);
    write_dataset(group, "image", H5T_NATIVE_FLOAT, {3, h, w}, sample.image.data(), level);
    const cv::Mat label = sample.label.isContinuous() ? sample.label : sample.label.clone();
    write_dataset(group, "label", H5T_NATIVE_UINT8, {h, w}, label.data, level);
    std::vector<uint8_t> ranks(7 * h * w);
    for (int k = 0; k < 7; ++k) {
      const cv::Mat plane = sample.ranks[k].isContinuous() ? sample.ranks[k] : sample.ranks[k].clone();
      std::copy(plane.data, plane.data + h * w, ranks.begin() + k * h * w);
    }
    write_dataset(group, "ranks", H5T_NATIVE_UINT8, {7, h, w}, ranks.data(), level);
    double meta[kMetaSize];
    for (int i = 0; i < 4; ++i) meta[i] = sample.box[i];
    for (int i = 0; i < 7; ++i) meta[4 + i] = sample.attributes[i];
    meta[11] = sample.scale;
    meta[12] = sample.original_width;
    meta[13] = sample.original_height;
    meta[14] = sample.category_index;
    write_dataset(group, "meta", H5T_NATIVE_DOUBLE, {kMetaSize}, meta, 0);  // written last: present means complete
  } catch (const std::exception& e) {
    H5Gclose(group);
    throw std::runtime_error("'" + path + "': " + e.what());
  }
  H5Gclose(group);
}

// What a sample that cannot be made leaves: its stamp and a mark, no arrays.
void store_unusable(hid_t file, const std::string& path, const std::string& id, const std::string& stamp) {
  const hid_t group = H5Gcreate2(file, id.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (group < 0) throw std::runtime_error("'" + path + "': cannot add " + id + " to the cache");
  try {
    write_string_attribute(group, "stamp", stamp);
    write_string_attribute(group, "unusable", "1");
  } catch (...) {
    H5Gclose(group);
    throw;
  }
  H5Gclose(group);
}

// An exclusive lock on <cache>.lock for the scope (flock: the kernel drops it when the holder dies).
class FillLock {
 public:
  FillLock(const std::string& cache_path, std::ostream& messages) {
    const std::string path = cache_path + ".lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error("'" + path + "': cannot open the cache's lock file: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
    messages << "affctx: waiting for another process to fill the cache " << cache_path << std::endl;
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno != EINTR) throw std::runtime_error("'" + path + "': cannot lock: " + std::strerror(errno));
    }
  }
  ~FillLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  FillLock(const FillLock&) = delete;
  FillLock& operator=(const FillLock&) = delete;

 private:
  int fd_ = -1;
};

// Writes <path>.filling: `key`, the old file's entries that `needed` does not replace, and the missing ones made
// on `threads` threads; then renames it over `path`. Returns the number of samples made.
size_t fill(const std::string& path, const std::string& key, hid_t old_file, const std::vector<CacheEntry>& needed,
            const std::vector<size_t>& missing, const CacheOptions& options) {
  std::ostream& messages = messages_of(options);
  const std::string filling = path + ".filling";
  if (fs::exists(filling)) {
    messages << "affctx: a fill of the cache " << path << " was interrupted (killed?): " << filling
             << " is discarded and the fill starts again" << std::endl;
    fs::remove(filling);
  }
  std::unique_lock<std::recursive_mutex> lock(hdf5_mutex());
  const hid_t file = H5Fcreate(filling.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw std::runtime_error("'" + filling + "': cannot create the cache file");
  try {
    write_string_attribute(file, kKeyAttribute, key);
    std::set<std::string> replaced;
    for (size_t k : missing) replaced.insert(needed[k].id);
    if (old_file >= 0) {
      for (const std::string& name : group_names(old_file))
        if (!replaced.count(name) && H5Ocopy(old_file, name.c_str(), file, name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
          throw std::runtime_error("cannot copy " + name + " from " + path);
    }
    lock.unlock();  // the workers take it in turn, to store
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    const size_t threads = std::min<size_t>(missing.size(), options.fill_threads > 0 ? options.fill_threads : cores);
    messages << "affctx: filling the cache " << path << ": " << missing.size() << " sample(s) to make on " << threads
             << " thread(s)" << std::endl;
    std::atomic<size_t> next{0};
    size_t done = 0, reported = 0;
    std::exception_ptr error;
    std::mutex error_mutex;
    const auto t0 = std::chrono::steady_clock::now();
    auto work = [&] {
      for (size_t i; (i = next++) < missing.size();) {
        {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (error) return;
        }
        try {
          const CacheEntry& entry = needed[missing[i]];
          std::optional<UmdSample> sample = entry.make();
          std::lock_guard<std::recursive_mutex> lock(hdf5_mutex());
          if (sample) {
            sample->id = entry.id;
            store_sample(file, filling, *sample, entry.stamp, options.deflate_level);
          } else {
            store_unusable(file, filling, entry.id, entry.stamp);
          }
          ++done;
          if (missing.size() >= 50 && (done == missing.size() || done >= reported + missing.size() / 10)) {
            reported = done;
            const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            messages << "affctx: cache " << done << "/" << missing.size() << " samples (" << static_cast<int>(s)
                     << " s)" << std::endl;
          }
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
        }
      }
    };
    std::vector<std::thread> pool;
    for (size_t t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    lock.lock();
    if (error) std::rethrow_exception(error);
  } catch (...) {
    if (!lock.owns_lock()) lock.lock();
    H5Fclose(file);
    std::error_code ignored;
    fs::remove(filling, ignored);
    throw;
  }
  H5Fclose(file);
  lock.unlock();
  std::error_code error;
  fs::rename(filling, path, error);
  if (error) {
    fs::remove(filling, error);
    throw std::runtime_error("cannot move the filled cache " + filling + " to " + path);
  }
  return missing.size();
}

}  // namespace

std::string source_stamp(const std::vector<std::string>& files) {
  std::string stamp;
  for (const auto& file : files) {
    std::error_code error;
    const auto size = fs::file_size(file, error);
    const auto time = fs::last_write_time(file, error).time_since_epoch().count();
    stamp += std::to_string(error ? 0 : size) + ":" + std::to_string(error ? 0 : time) + ";";
  }
  return stamp;
}

SampleCache::SampleCache(const std::string& dir, const std::string& key, const std::vector<CacheEntry>& needed,
                         const CacheOptions& options) {
  std::unique_lock<std::recursive_mutex> lock(hdf5_mutex());
  const QuietHdf5Errors quiet;  // failures here are expected (probing a stale file)
  fs::create_directories(dir);
  char name[64];
  std::snprintf(name, sizeof(name), "umd_%016llx.h5", static_cast<unsigned long long>(fnv1a(key)));
  path_ = (fs::path(dir) / name).string();

  std::string why;
  file_ = open_readonly(path_, key, &why);
  if (file_ >= 0 && missing_entries(file_, needed).empty()) return;
  if (file_ >= 0) H5Fclose(file_);
  file_ = -1;
  lock.unlock();
  {
    const FillLock fill_lock(path_, messages_of(options));
    // Another process may have filled it while this one waited.
    lock.lock();
    const hid_t old_file = open_readonly(path_, key, &why);
    std::vector<size_t> missing;
    if (old_file >= 0) {
      missing = missing_entries(old_file, needed);
    } else {
      for (size_t k = 0; k < needed.size(); ++k) missing.push_back(k);
      if (why != "absent")
        messages_of(options) << "affctx: warning: cache '" << path_ << "' is " << why << "; rebuilding it" << std::endl;
    }
    lock.unlock();
    try {
      if (!missing.empty()) filled_ = fill(path_, key, old_file, needed, missing, options);
    } catch (...) {
      lock.lock();
      if (old_file >= 0) H5Fclose(old_file);
      throw;
    }
    lock.lock();
    if (old_file >= 0) H5Fclose(old_file);
  }
  file_ = open_readonly(path_, key, &why);
  if (file_ < 0) throw std::runtime_error("'" + path_ + "': the cache file just filled is " + why);
}

SampleCache::~SampleCache() {
  std::lock_guard<std::recursive_mutex> lock(hdf5_mutex());
  if (file_ >= 0) H5Fclose(file_);
}

std::optional<UmdSample> SampleCache::load(const std::string& id, const std::string& stamp) const {
  std::lock_guard<std::recursive_mutex> lock(hdf5_mutex());
  const QuietHdf5Errors quiet;  // failures here are expected (probing a stale file)
  if (H5Lexists(file_, id.c_str(), H5P_DEFAULT) <= 0) return std::nullopt;
  const hid_t group = H5Gopen2(file_, id.c_str(), H5P_DEFAULT);
  if (group < 0) return std::nullopt;
  std::optional<UmdSample> result;
  const auto image_dims = dataset_dims(group, "image");
  const auto ranks_dims = dataset_dims(group, "ranks");
  const auto meta_dims = dataset_dims(group, "meta");
  if (read_string_attribute(group, "stamp") == stamp && image_dims.size() == 3 && image_dims[0] == 3 &&
      ranks_dims.size() == 3 && ranks_dims[0] == 7 && ranks_dims[1] == image_dims[1] &&
      ranks_dims[2] == image_dims[2] && meta_dims.size() == 1 && meta_dims[0] == kMetaSize) {
    const int h = static_cast<int>(image_dims[1]), w = static_cast<int>(image_dims[2]);
    UmdSample sample;
    sample.id = id;
    sample.category = read_string_attribute(group, "category");
    sample.image = Tensor(Shape{3, h, w});
    sample.label.create(h, w, CV_8U);
    std::vector<uint8_t> ranks(static_cast<size_t>(7) * h * w);
    double meta[kMetaSize];
    if (read_dataset(group, "image", H5T_NATIVE_FLOAT, sample.image.data()) &&
        read_dataset(group, "label", H5T_NATIVE_UINT8, sample.label.data) &&
        read_dataset(group, "ranks", H5T_NATIVE_UINT8, ranks.data()) &&
        read_dataset(group, "meta", H5T_NATIVE_DOUBLE, meta)) {
      for (int k = 0; k < 7; ++k)
        sample.ranks.push_back(cv::Mat(h, w, CV_8U, ranks.data() + static_cast<size_t>(k) * h * w).clone());
      for (int i = 0; i < 4; ++i) sample.box[i] = static_cast<float>(meta[i]);
      for (int i = 0; i < 7; ++i) sample.attributes[i] = static_cast<float>(meta[4 + i]);
      sample.scale = static_cast<float>(meta[11]);
      sample.original_width = static_cast<int>(meta[12]);
      sample.original_height = static_cast<int>(meta[13]);
      sample.category_index = static_cast<int>(meta[14]);
      result = std::move(sample);
    }
  }
  H5Gclose(group);
  return result;
}

}  // namespace affctx::datasets
