#include "datasets/cache.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include <hdf5.h>

#include "datasets/atomic_file.h"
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

// HDF5 prints an error stack for every failed call; failures here are expected (probing a stale file) and
// reported by us, so printing is off while one of these is alive.
struct QuietHdf5 {
  H5E_auto2_t func = nullptr;
  void* data = nullptr;
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func, data); }
};

std::string read_string_attribute(hid_t object, const char* name) {
  if (H5Aexists(object, name) <= 0) return {};
  const hid_t attr = H5Aopen(object, name, H5P_DEFAULT);
  const hid_t type = H5Aget_type(attr);
  std::string value(H5Tget_size(type), '\0');
  const hid_t mem_type = H5Tcopy(H5T_C_S1);
  H5Tset_size(mem_type, value.size());
  const herr_t status = H5Aread(attr, mem_type, value.data());
  H5Tclose(mem_type);
  H5Tclose(type);
  H5Aclose(attr);
  if (status < 0) return {};
  return value;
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

void write_dataset(hid_t group, const char* name, hid_t type, std::vector<hsize_t> dims, const void* data) {
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t set = H5Dcreate2(group, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const herr_t status = set < 0 ? -1 : H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  if (set >= 0) H5Dclose(set);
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

SampleCache::SampleCache(const std::string& dir, const std::string& key) {
  std::lock_guard<std::recursive_mutex> lock(hdf5_mutex());
  QuietHdf5 quiet;
  fs::create_directories(dir);
  char name[64];
  std::snprintf(name, sizeof(name), "umd_%016llx.h5", static_cast<unsigned long long>(fnv1a(key)));
  path_ = (fs::path(dir) / name).string();

  if (fs::exists(path_)) {
    file_ = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (file_ >= 0 && read_string_attribute(file_, kKeyAttribute) == key) return;
    // A sound HDF5 file that will not open is most likely held (locked) by another process: leave it alone.
    if (file_ < 0 && H5Fis_hdf5(path_.c_str()) > 0)
      throw CacheBusyError("cache '" + path_ + "' cannot be opened (in use by another process?)");
    std::cerr << "affctx: warning: cache '" << path_ << "' is unreadable or was made with other settings; "
              << "rebuilding it\n";
    if (file_ >= 0) H5Fclose(file_);
    file_ = -1;
  }
  // A fresh, empty cache appears atomically; samples are then added one group at a time.
  write_atomically(path_, [&](const std::string& temp) {
    const hid_t file = H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file < 0) throw std::runtime_error("'" + path_ + "': cannot create the cache file");
    try {
      write_string_attribute(file, kKeyAttribute, key);
    } catch (...) {
      H5Fclose(file);
      throw;
    }
    H5Fclose(file);
  });
  file_ = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file_ < 0) throw std::runtime_error("'" + path_ + "': cannot open the cache file it just made");
}

SampleCache::~SampleCache() {
  std::lock_guard<std::recursive_mutex> lock(hdf5_mutex());
  if (file_ >= 0) H5Fclose(file_);
}

std::optional<UmdSample> SampleCache::load(const std::string& id, const std::string& stamp) const {
  std::lock_guard<std::recursive_mutex> lock(hdf5_mutex());
  QuietHdf5 quiet;
  if (H5Lexists(file_, id.c_str(), H5P_DEFAULT) <= 0) return std::nullopt;
  const hid_t group = H5Gopen2(file_, id.c_str(), H5P_DEFAULT);
  if (group < 0) return std::nullopt;
  std::optional<UmdSample> result;
  const auto image_dims = dataset_dims(group, "image");
  const auto ranks_dims = dataset_dims(group, "ranks");
  const auto meta_dims = dataset_dims(group, "meta");  // written last: present means complete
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

void SampleCache::store(const UmdSample& sample, const std::string& stamp) {
  if (sample.flipped) throw std::invalid_argument("SampleCache::store: the cache holds unflipped samples");
  std::lock_guard<std::recursive_mutex> lock(hdf5_mutex());
  QuietHdf5 quiet;
  // An older or half-written entry of this frame goes first (its space is not reclaimed; rebuild to compact).
  if (H5Lexists(file_, sample.id.c_str(), H5P_DEFAULT) > 0) H5Ldelete(file_, sample.id.c_str(), H5P_DEFAULT);
  const hid_t group = H5Gcreate2(file_, sample.id.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (group < 0) throw std::runtime_error("'" + path_ + "': cannot add " + sample.id + " to the cache");
  try {
    const hsize_t h = sample.height(), w = sample.width();
    write_string_attribute(group, "stamp", stamp);
    write_string_attribute(group, "category", sample.category);
    write_dataset(group, "image", H5T_NATIVE_FLOAT, {3, h, w}, sample.image.data());
    const cv::Mat label = sample.label.isContinuous() ? sample.label : sample.label.clone();
    write_dataset(group, "label", H5T_NATIVE_UINT8, {h, w}, label.data);
    std::vector<uint8_t> ranks(7 * h * w);
    for (int k = 0; k < 7; ++k) {
      const cv::Mat plane = sample.ranks[k].isContinuous() ? sample.ranks[k] : sample.ranks[k].clone();
      std::copy(plane.data, plane.data + h * w, ranks.begin() + k * h * w);
    }
    write_dataset(group, "ranks", H5T_NATIVE_UINT8, {7, h, w}, ranks.data());
    double meta[kMetaSize];
    for (int i = 0; i < 4; ++i) meta[i] = sample.box[i];
    for (int i = 0; i < 7; ++i) meta[4 + i] = sample.attributes[i];
    meta[11] = sample.scale;
    meta[12] = sample.original_width;
    meta[13] = sample.original_height;
    meta[14] = sample.category_index;
    write_dataset(group, "meta", H5T_NATIVE_DOUBLE, {kMetaSize}, meta);
  } catch (const std::exception& e) {
    H5Gclose(group);
    throw std::runtime_error("'" + path_ + "': " + e.what());
  }
  H5Gclose(group);
  H5Fflush(file_, H5F_SCOPE_LOCAL);
}

}  // namespace affctx::datasets
