// The process's resident memory, read from /proc/self/status (Linux): VmRSS now and VmHWM, the peak since start.
// Used to check that a long run's memory stays flat and to report peak memory in benchmarks.
#pragma once

#include <cstdint>
#include <string>

namespace affctx {
namespace train {

struct MemoryUsage {
  int64_t rss_bytes = 0;
  int64_t peak_rss_bytes = 0;
};

// Throws std::runtime_error when /proc/self/status cannot be read or lacks the fields.
MemoryUsage memory_usage();
// Parses the text of a /proc/<pid>/status file; `source` names it in errors.
MemoryUsage parse_proc_status(const std::string& text, const std::string& source);

}  // namespace train
}  // namespace affctx
