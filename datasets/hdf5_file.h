// HDF5 files that others wrote (pretrained and trained weights, checkpoints, v7.3 .mat labels), opened read-only
// through a file driver of our own. HDF5 1.10's standard drivers (sec2, stdio, core) all let the library's
// metadata accumulator serve reads, and on some damaged files the accumulator copies from a NULL buffer: a crash
// inside H5Fopen (H5F__accum_read), found by fuzzing. This driver reads with pread and does not ask for the
// accumulator, so HDF5 reads every piece of metadata from the file and such a file fails with HDF5's own error.
#pragma once

#include <cstdint>
#include <string>

#include <hdf5.h>

namespace affctx::datasets {

// Owns one HDF5 identifier and closes it with the matching H5?close.
class H5Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  H5Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  ~H5Handle() {
    if (id_ >= 0) close_(id_);
  }
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  Closer close_;
};

// HDF5 prints an error stack for every failed call; where we report failures ourselves (naming the file),
// printing is off while one of these lives.
class QuietHdf5Errors {
 public:
  QuietHdf5Errors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5Errors(const QuietHdf5Errors&) = delete;
  QuietHdf5Errors& operator=(const QuietHdf5Errors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// A fixed-length string attribute's value, up to its first NUL; "" when the attribute is absent, is not a
// fixed-length string, declares more than `max_bytes` (a damaged file's size field), or cannot be read.
std::string read_string_attribute(hid_t object, const char* name, size_t max_bytes = SIZE_MAX);

// Opens `path` read-only through the driver above. Returns the file's id (close it with H5Fclose), or a negative
// id when HDF5 cannot open it, as H5Fopen does. Call with hdf5_mutex() held: the library is not thread-safe.
hid_t open_hdf5_read_only(const std::string& path);

}  // namespace affctx::datasets
