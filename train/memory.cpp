#include "train/memory.h"

#include <malloc.h>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace affctx {
namespace train {
namespace {

// Finds "Field:   1234 kB" and returns bytes, or -1.
int64_t field_bytes(const std::string& text, const std::string& field) {
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.compare(0, field.size() + 1, field + ":") != 0) continue;
    std::istringstream value(line.substr(field.size() + 1));
    int64_t amount = 0;
    std::string unit;
    if (!(value >> amount)) return -1;
    value >> unit;
    return unit == "kB" ? amount * 1024 : amount;
  }
  return -1;
}

}  // namespace

MemoryUsage parse_proc_status(const std::string& text, const std::string& source) {
  MemoryUsage usage;
  usage.rss_bytes = field_bytes(text, "VmRSS");
  usage.peak_rss_bytes = field_bytes(text, "VmHWM");
  if (usage.rss_bytes < 0 || usage.peak_rss_bytes < 0)
    throw std::runtime_error(source + ": no VmRSS/VmHWM lines (not a Linux /proc status file?)");
  return usage;
}

MemoryUsage memory_usage() {
  const char* path = "/proc/self/status";
  std::ifstream in(path);
  if (!in) throw std::runtime_error(std::string("cannot read ") + path);
  std::stringstream text;
  text << in.rdbuf();
  return parse_proc_status(text.str(), path);
}

void tune_allocator_for_training() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
}

}  // namespace train
}  // namespace affctx
