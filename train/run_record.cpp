#include "train/run_record.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <thread>

#include "core/atomic_file.h"
#include "core/json_file.h"

namespace affctx::train {
namespace {

constexpr const char* kFormat = "affctx-run-1";

// The value of the first "key : value" line of a /proc file that starts with `key` ("" when there is none).
std::string proc_field(const char* file, const std::string& key) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.compare(0, key.size(), key) != 0) continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const size_t begin = line.find_first_not_of(" \t", colon + 1);
    return begin == std::string::npos ? std::string() : line.substr(begin);
  }
  return {};
}

double rounded(double value, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::isfinite(value) ? std::round(value * scale) / scale : 0.0;
}

}  // namespace

std::string utc_timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

nlohmann::ordered_json machine_facts() {
  char host[256] = {};
  if (::gethostname(host, sizeof(host) - 1) != 0) host[0] = '\0';
  // "MemTotal:       131899284 kB"
  const double memory_kib = std::atof(proc_field("/proc/meminfo", "MemTotal").c_str());
  return {{"cpu", proc_field("/proc/cpuinfo", "model name")},
          {"cores", std::thread::hardware_concurrency()},
          {"memory_gib", rounded(memory_kib / (1024.0 * 1024.0), 1)},
          {"host", std::string(host)}};
}

RunRecord::RunRecord(std::filesystem::path run_dir, bool resumed)
    : path_(std::move(run_dir) / "run.json"), started_(utc_timestamp()) {
  if (!resumed || !std::filesystem::exists(path_)) return;
  try {
    std::ifstream in(path_);
    const nlohmann::json earlier = nlohmann::json::parse(in);
    if (!json_format_is(earlier, kFormat)) return;
    started_ = earlier.value("started", started_);
    earlier_seconds_ = earlier.value("seconds", 0.0);
  } catch (const nlohmann::json::exception&) {
    // Half a record cannot be told from a wrong one: this invocation's facts replace it.
  }
}

void RunRecord::write(const RunFacts& facts) const {
  // In the order a reader looks for them (ordered_json keeps it; json would sort the keys).
  nlohmann::ordered_json j = {{"format", kFormat},
                              {"name", facts.name},
                              {"config", facts.config.string()},
                              {"status", facts.status},
                              {"started", started_},
                              {"finished", facts.status == "running" ? nlohmann::ordered_json()
                                                                     : nlohmann::ordered_json(utc_timestamp())},
                              {"iterations", facts.iterations},
                              {"total_iterations", facts.total_iterations},
                              {"ranks", facts.ranks},
                              {"threads_per_rank", facts.threads_per_rank},
                              {"effective_batch", facts.effective_batch},
                              {"seconds", rounded(earlier_seconds_ + facts.seconds, 3)},
                              {"images_per_second", rounded(facts.images_per_second, 3)},
                              {"peak_rss_mib", rounded(static_cast<double>(facts.peak_rss_bytes) / (1 << 20), 1)},
                              {"machine", machine_facts()}};
  if (!facts.affctx_version.empty()) j["affctx_version"] = facts.affctx_version;
  write_file_atomically(path_, j.dump(2) + "\n");
}

}  // namespace affctx::train
