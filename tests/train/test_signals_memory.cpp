// Stop signals set the polled flag and the previous handlers come back; memory usage reads /proc.
#include <gtest/gtest.h>
#include <sys/mman.h>

#include <csignal>
#include <vector>

#include "temp_dir.h"
#include "train/memory.h"
#include "train/signals.h"

namespace affctx {
namespace train {
namespace {

TEST(StopSignals, SigintAndSigtermRequestAStop) {
  for (int signal_number : {SIGINT, SIGTERM}) {
    StopSignalScope scope;
    EXPECT_FALSE(stop_requested());
    std::raise(signal_number);
    EXPECT_TRUE(stop_requested());
    EXPECT_EQ(stop_signal(), signal_number);
    clear_stop_request();
    EXPECT_FALSE(stop_requested());
  }
}

TEST(StopSignals, PreviousHandlerIsRestoredAndScopesDoNotNest) {
  struct sigaction before {};
  sigaction(SIGTERM, nullptr, &before);
  {
    StopSignalScope scope;
    EXPECT_THROW(StopSignalScope(), std::logic_error);
    struct sigaction during {};
    sigaction(SIGTERM, nullptr, &during);
    EXPECT_NE(during.sa_handler, before.sa_handler);
  }
  struct sigaction after {};
  sigaction(SIGTERM, nullptr, &after);
  EXPECT_EQ(after.sa_handler, before.sa_handler);
}

TEST(Memory, ReadsCurrentAndPeakRss) {
  const MemoryUsage before = memory_usage();
  EXPECT_GT(before.rss_bytes, 0);
  EXPECT_GE(before.peak_rss_bytes, before.rss_bytes);
  // Touch 64 MiB: the resident size must rise by most of it, and the peak is at least that. (Not "the peak rises":
  // run after other tests in one process, the peak may already lie above before + 64 MiB.) Fresh pages from mmap,
  // each written once: a malloc'd block may reuse pages already resident, and a sanitizer's memset may release
  // shadow pages as it fills, so neither would say what this test asks.
  constexpr size_t kBytes = size_t{64} << 20;
  void* mapped = mmap(nullptr, kBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(mapped, MAP_FAILED);
  volatile char* block = static_cast<volatile char*>(mapped);
  for (size_t at = 0; at < kBytes; at += 4096) block[at] = 1;
  const MemoryUsage after = memory_usage();
  EXPECT_GT(after.rss_bytes, before.rss_bytes + (32 << 20));
  EXPECT_GE(after.peak_rss_bytes, after.rss_bytes);
  munmap(mapped, kBytes);
}

TEST(Memory, ParsesProcStatusText) {
  const MemoryUsage usage = parse_proc_status("Name:\tx\nVmHWM:\t  2048 kB\nVmRSS:\t  1024 kB\n", "status");
  EXPECT_EQ(usage.rss_bytes, 1024 * 1024);
  EXPECT_EQ(usage.peak_rss_bytes, 2048 * 1024);
  EXPECT_NE(error_of<std::runtime_error>([] { parse_proc_status("Name: x\n", "fake/status"); }).find("fake/status"),
            std::string::npos);
}

}  // namespace
}  // namespace train
}  // namespace affctx
