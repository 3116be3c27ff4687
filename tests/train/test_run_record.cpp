// RUN/run.json (train/run_record.h): the facts of a training run for a report page, written at the start
// ("running") and at the end ("finished" or "stopped"), with every field of its documented type; a resumed run keeps
// the first start's time and adds to the seconds.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/json_file.h"
#include "temp_dir.h"
#include "tiny_run.h"
#include "train/run_record.h"

namespace affctx::train {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

bool is_utc_timestamp(const json& value) {
  return value.is_string() &&
         std::regex_match(value.get<std::string>(), std::regex("[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z"));
}

TrainResult train_quietly(const Experiment& ex, TrainOptions options) {
  std::ostringstream quiet;
  options.log = &quiet;
  return run_training(ex, options);
}

TEST(RunRecord, AFinishedRunHasEveryFieldOfItsType) {
  TempDir dir;
  json while_running;
  TrainOptions options;
  options.program_version = "1.2.3";
  options.after_iteration = [&](int64_t iteration) {
    if (iteration == 1) while_running = read_json_file(dir / "run" / "run.json");
  };
  train_quietly(tiny_experiment(dir / "run", 3), options);
  EXPECT_EQ(while_running["status"], "running");
  EXPECT_TRUE(while_running["finished"].is_null());
  EXPECT_EQ(while_running["iterations"], 0);

  const json run = read_json_file(dir / "run" / "run.json");
  EXPECT_EQ(run["format"], "affctx-run-1");
  EXPECT_EQ(run["name"], "affcontext_cpu");
  ASSERT_TRUE(run["config"].is_string());
  EXPECT_EQ(fs::path(run["config"].get<std::string>()), fs::path(tiny_config_path()).lexically_normal());
  EXPECT_EQ(run["status"], "finished");
  EXPECT_TRUE(is_utc_timestamp(run["started"])) << run["started"];
  EXPECT_TRUE(is_utc_timestamp(run["finished"])) << run["finished"];
  EXPECT_GE(run["finished"].get<std::string>(), run["started"].get<std::string>());
  for (const char* key : {"iterations", "total_iterations", "ranks", "threads_per_rank", "effective_batch"})
    EXPECT_TRUE(run[key].is_number_integer()) << key << ": " << run[key];
  EXPECT_EQ(run["iterations"], 3);
  EXPECT_EQ(run["total_iterations"], 3);
  EXPECT_EQ(run["ranks"], 1);
  EXPECT_GE(run["threads_per_rank"].get<int>(), 1);
  EXPECT_EQ(run["effective_batch"], 1);
  for (const char* key : {"seconds", "images_per_second", "peak_rss_mib"}) {
    ASSERT_TRUE(run[key].is_number()) << key << ": " << run[key];
    EXPECT_GT(run[key].get<double>(), 0.0) << key;
  }
  const json& machine = run["machine"];
  ASSERT_TRUE(machine.is_object()) << machine;
  EXPECT_TRUE(machine["cpu"].is_string()) << machine;
  EXPECT_TRUE(machine["cores"].is_number_integer()) << machine;
  EXPECT_GE(machine["cores"].get<int>(), 1);
  EXPECT_TRUE(machine["memory_gib"].is_number()) << machine;
  EXPECT_GT(machine["memory_gib"].get<double>(), 0.0);
  EXPECT_TRUE(machine["host"].is_string()) << machine;
  EXPECT_EQ(run["affctx_version"], "1.2.3");
}

TEST(RunRecord, AStoppedRunSaysSoAndItsResumeKeepsTheFirstStartAndAddsItsSeconds) {
  TempDir dir;
  const Experiment ex = tiny_experiment(dir / "run", 4);
  TrainOptions first;
  first.stop_after = 2;
  train_quietly(ex, first);
  json run = read_json_file(dir / "run" / "run.json");
  EXPECT_EQ(run["status"], "stopped");
  EXPECT_TRUE(is_utc_timestamp(run["finished"])) << run["finished"];
  EXPECT_EQ(run["iterations"], 2);
  EXPECT_EQ(run.count("affctx_version"), 0u);  // none given

  // Marks that only the first invocation could have left.
  run["started"] = "2000-01-01T00:00:00Z";
  run["seconds"] = 1000.0;
  write_file_atomically(dir / "run" / "run.json", run.dump());
  TrainOptions resume;
  resume.resume = true;
  train_quietly(ex, resume);
  run = read_json_file(dir / "run" / "run.json");
  EXPECT_EQ(run["status"], "finished");
  EXPECT_EQ(run["iterations"], 4);
  EXPECT_EQ(run["started"], "2000-01-01T00:00:00Z");
  EXPECT_GT(run["seconds"].get<double>(), 1000.0);

  // A training started afresh in the same folder is a new run.
  train_quietly(ex, {});
  run = read_json_file(dir / "run" / "run.json");
  EXPECT_NE(run["started"], "2000-01-01T00:00:00Z");
  EXPECT_LT(run["seconds"].get<double>(), 1000.0);
}

}  // namespace
}  // namespace affctx::train
