#include "datasets/atomic_file.h"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <thread>

#include <unistd.h>

namespace affctx::datasets {

namespace {

// Unique per process and call, so parallel writers of different files in one folder never share a temp name.
std::string temp_name_for(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  const std::filesystem::path p(path);
  // The extension is kept so libraries that pick a format by suffix (OpenCV, HDF5 tools) still see it.
  return (p.parent_path() / (".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++) + "." +
                             p.filename().string()))
      .string();
}

}  // namespace

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string temp = temp_name_for(path);
  try {
    write(temp);
    std::filesystem::rename(temp, path);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    throw;
  }
}

void write_bytes_atomically(const std::string& path, const std::vector<unsigned char>& bytes) {
  write_atomically(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw std::runtime_error("cannot write '" + path + "'");
  });
}

}  // namespace affctx::datasets
