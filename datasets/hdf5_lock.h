// The Debian HDF5 library is built without its thread-safety option, so every HDF5 call in the process (our
// cache, and matio when it reads or writes a v7.3 .mat file) is made while holding this one mutex.
#pragma once

#include <mutex>

namespace affctx::datasets {

inline std::recursive_mutex& hdf5_mutex() {
  static std::recursive_mutex mutex;
  return mutex;
}

}  // namespace affctx::datasets
