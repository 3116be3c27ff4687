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

// Keeps large freed blocks in the heap instead of returning them to the kernel (glibc's default above 128 KiB):
// training frees and reallocates the same activations every iteration, and each fresh mapping is faulted in
// again. Called once by affctx's main(); also by tests that measure memory the way the program runs.
void tune_allocator_for_training();

}  // namespace train
}  // namespace affctx
