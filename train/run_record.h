// RUN/run.json: a training run's facts for a report page (docs/design/training.md, the run folder): what ran, how
// far it got, how fast, on what machine. Rank 0 writes it atomically when the training starts ("status":
// "running") and when it ends ("finished", or "stopped" by a signal or --stop-after); a run that died keeps
// "running". A resumed run keeps the "started" of its first start and adds its time to "seconds".
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace affctx::train {

// What run.json says besides the clock and the machine.
struct RunFacts {
  std::string name;              // the experiment's name
  std::filesystem::path config;  // the config file it was read from
  std::string status;            // "running" | "finished" | "stopped"
  int64_t iterations = 0;        // done, counting those before a resume
  int64_t total_iterations = 0;  // of the schedule
  int ranks = 1;
  int threads_per_rank = 1;
  int64_t effective_batch = 1;
  double seconds = 0;            // this invocation's wall time
  double images_per_second = 0;  // this invocation's, over all ranks
  int64_t peak_rss_bytes = 0;    // this process's (rank 0's)
  std::string affctx_version;    // empty: left out
};

class RunRecord {
 public:
  // `resumed`: the training continues a checkpoint of run_dir, so an earlier invocation's run.json lends its
  // "started" and "seconds" (an unreadable or foreign file is replaced by a fresh record); otherwise the run starts
  // now.
  RunRecord(std::filesystem::path run_dir, bool resumed);
  // Writes run_dir/run.json atomically ("finished" is the time of this call unless the status is "running").
  void write(const RunFacts& facts) const;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::string started_;         // UTC ISO-8601
  double earlier_seconds_ = 0;  // of the invocations before a resume
};

// {"cpu": model name from /proc/cpuinfo, "cores": std::thread::hardware_concurrency, "memory_gib": MemTotal from
// /proc/meminfo, "host"}; "" or 0 where the machine does not say.
nlohmann::ordered_json machine_facts();

// The time now in UTC, as "2026-01-02T03:04:05Z".
std::string utc_timestamp();

}  // namespace affctx::train
