// `affctx train` as users run it: --config with --out and --set overrides resolve into the run folder's
// config.yaml, --resume continues, and a bad override fails with the key named and a non-zero exit.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>

#include <yaml-cpp/yaml.h>

#include "tests/train/temp_dir.h"
#include "tests/run_affctx.h"
#include "tests/train/tiny_run.h"
#include "model/checkpoint.h"

namespace affctx::train {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

using testing::Outcome;
using testing::quoted;
using testing::run_affctx;

size_t occurrences(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + part.size())) ++n;
  return n;
}

// What Open MPI prints when it ends a job itself: none of it belongs after an error affctx has explained.
void expect_no_mpi_banners(const Outcome& outcome) {
  EXPECT_FALSE(contains(outcome.output, "MPI_ABORT")) << outcome.output;
  EXPECT_FALSE(contains(outcome.output, "Primary job")) << outcome.output;
  EXPECT_FALSE(contains(outcome.output, "ORTE_ERROR_LOG")) << outcome.output;
  EXPECT_FALSE(contains(outcome.output, "help message")) << outcome.output;
}

// The tiny overrides minus the keys a test passes on the command line itself.
std::string set_arguments(const std::vector<std::string>& overrides, const std::vector<std::string>& except) {
  std::string out;
  for (const std::string& o : overrides) {
    const std::string key = o.substr(0, o.find('='));
    if (std::find(except.begin(), except.end(), key) == except.end()) out += " --set " + quoted(o);
  }
  return out;
}

// --ranks 2 starts mpirun: two ranks train one model (half the iterations of one image each, as the schedule is
// counted in images), only rank 0 writes, and the run then resumes on one process with the rest of the schedule.
TEST(TrainCommand, RanksStartsMpirunAndTheRunResumesOnOneProcess) {
  TempDir dir;
  const fs::path run = dir / "run";
  const std::string sets = set_arguments(tiny_overrides(dir / "ignored", 3), {"output_dir", "solver.iterations"});
  const std::string base = "train --config " + quoted(tiny_config_path()) + " --out " + quoted(run.string()) + sets +
                           " --set solver.iterations=12";
  const Outcome two = run_affctx(base + " --ranks 2 --stop-after 4");
  ASSERT_EQ(two.exit_code, 0) << two.output;
  EXPECT_TRUE(contains(two.output, "starting 2 ranks: mpirun -q -np 2")) << two.output;
  EXPECT_TRUE(contains(two.output, "on 2 ranks")) << two.output;
  // The CPU configs keep the rate at a larger batch (lr_scaling none); linear would double it.
  EXPECT_TRUE(contains(two.output, "effective batch 2; learning rate 0.01")) << two.output;
  EXPECT_TRUE(contains(two.output, "iterations 4/6")) << two.output;
  // Where rank 0's time went: its parts are measured inside the run's wall time.
  std::smatch parts, total;
  const std::regex parts_line(
      "rank 0: forward and backward ([0-9.e-]+) s, waiting for the slowest rank ([0-9.e-]+) s, "
      "gradient allreduce ([0-9.e-]+) s");
  ASSERT_TRUE(std::regex_search(two.output, parts, parts_line)) << two.output;
  ASSERT_TRUE(std::regex_search(two.output, total, std::regex("iterations 4/6 in ([0-9.e-]+) s"))) << two.output;
  const double compute = std::stod(parts[1]), wait = std::stod(parts[2]), allreduce = std::stod(parts[3]);
  EXPECT_GT(compute, 0.0);
  EXPECT_GE(wait, 0.0);
  EXPECT_GT(allreduce, 0.0);
  EXPECT_LE(compute + wait + allreduce, std::stod(total[1]));
  EXPECT_EQ(loss_rows(run / "loss.csv").size(), 4u);  // one writer
  const Outcome one = run_affctx(base + " --resume");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  EXPECT_TRUE(contains(one.output, "its effective batch was 2, now 1")) << one.output;
  EXPECT_TRUE(contains(one.output, "iterations 8/8")) << one.output;  // 4 + the 4 images left, one each
  EXPECT_TRUE(fs::exists(run / "weights.h5"));
}

// A wrong key under --ranks: the launcher reads the config as the ranks would, so the error is printed once and no
// rank (no MPI) starts.
TEST(TrainCommand, AConfigErrorUnderRanksIsPrintedOnceBeforeAnyRankStarts) {
  TempDir dir;
  const std::string sets = set_arguments(tiny_overrides(dir / "ignored", 3), {"output_dir"});
  const Outcome two = run_affctx("train --config " + quoted(tiny_config_path()) + " --out " +
                                 quoted((dir / "run").string()) + sets + " --set solver.bogus=1 --ranks 2");
  EXPECT_EQ(two.exit_code, 1) << two.output;
  EXPECT_EQ(occurrences(two.output, "never read"), 1u) << two.output;
  EXPECT_TRUE(contains(two.output, "affctx: error: 1 config key(s) were never read")) << two.output;
  EXPECT_TRUE(contains(two.output, "--set solver.bogus=1: solver.bogus")) << two.output;
  EXPECT_FALSE(contains(two.output, "starting 2 ranks")) << two.output;
  expect_no_mpi_banners(two);
  EXPECT_FALSE(fs::exists(dir / "run"));
}

// An error every rank meets in its setup (a data.root that does not exist: the config reads, the dataset does
// not open): the ranks agree on it, rank 0 prints it once, and every rank leaves MPI normally with exit code 1.
TEST(TrainCommand, ASetupErrorOfEveryRankIsPrintedOnce) {
  TempDir dir;
  const fs::path missing = dir / "no_dataset_here";
  const std::string sets = set_arguments(tiny_overrides(dir / "ignored", 3), {"output_dir", "data.root"});
  const Outcome two = run_affctx("train --config " + quoted(tiny_config_path()) + " --out " +
                                 quoted((dir / "run").string()) + sets + " --set data.root=" +
                                 quoted(missing.string()) + " --ranks 2");
  EXPECT_EQ(two.exit_code, 1) << two.output;
  EXPECT_TRUE(contains(two.output, "starting 2 ranks")) << two.output;  // the launcher's check passed it
  EXPECT_EQ(occurrences(two.output, "affctx: error on every rank (2 ranks): '" + missing.string() + "'"), 1u)
      << two.output;
  EXPECT_EQ(occurrences(two.output, "is not a UMD part-affordance dataset"), 1u) << two.output;
  EXPECT_EQ(occurrences(two.output, "affctx: error"), 1u) << two.output;
  expect_no_mpi_banners(two);
}

// An error that only rank 0 meets in the setup (it alone creates the output folder; here a file is in the way):
// rank 1 learns of it at the setup's agreement instead of waiting in a collective, rank 0 prints it, and the job
// ends without MPI_Abort.
TEST(TrainCommand, ASetupErrorOfOneRankIsPrintedByThatRankAndEveryRankEnds) {
  TempDir dir;
  const fs::path in_the_way = dir / "run";
  { std::ofstream(in_the_way) << "not a folder\n"; }
  const std::string sets = set_arguments(tiny_overrides(dir / "ignored", 3), {"output_dir"});
  const Outcome two = run_affctx("train --config " + quoted(tiny_config_path()) + " --out " +
                                 quoted(in_the_way.string()) + sets + " --ranks 2");
  EXPECT_EQ(two.exit_code, 1) << two.output;
  EXPECT_EQ(occurrences(two.output, "affctx: error on rank 0 of 2: "), 1u) << two.output;
  EXPECT_EQ(occurrences(two.output, "affctx: error"), 1u) << two.output;
  EXPECT_TRUE(contains(two.output, in_the_way.string())) << two.output;
  expect_no_mpi_banners(two);
  std::ifstream kept(in_the_way);
  std::string line;
  std::getline(kept, line);
  EXPECT_EQ(line, "not a folder");
}

// An error that only rank 0 meets in the middle of the training (its checkpoint cannot be written: a folder is
// where the file goes) while rank 1 waits in the next step's collective: the job is ended with MPI_Abort, the
// error printed once, and mpirun -q adds no banner of its own.
TEST(TrainCommand, AnErrorOnOneRankInTheMiddleOfTrainingEndsEveryRankPrintedOnce) {
  TempDir dir;
  const fs::path run = dir / "run";
  const fs::path blocked = run / "checkpoints" / "ckpt_00000002.h5";
  fs::create_directories(blocked / "in_the_way");
  const std::string sets =
      set_arguments(tiny_overrides(dir / "ignored", 3), {"output_dir", "solver.iterations", "checkpoint.interval"});
  const Outcome two = run_affctx("train --config " + quoted(tiny_config_path()) + " --out " + quoted(run.string()) +
                                 sets + " --set solver.iterations=12 --set checkpoint.interval=2 --ranks 2");
  EXPECT_NE(two.exit_code, 0) << two.output;
  EXPECT_EQ(occurrences(two.output, "affctx: error on rank 0 of 2: "), 1u) << two.output;
  EXPECT_EQ(occurrences(two.output, "affctx: error"), 1u) << two.output;
  EXPECT_TRUE(contains(two.output, "ckpt_00000002.h5")) << two.output;
  EXPECT_TRUE(contains(two.output, "stopping every rank")) << two.output;
  expect_no_mpi_banners(two);
  EXPECT_FALSE(fs::exists(run / "weights.h5"));
}

TEST(TrainCommand, OutAndSetOverridesReachTheRunFolderAndResumeContinues) {
  TempDir dir;
  const fs::path run = dir / "run";
  const std::string sets = set_arguments(tiny_overrides(dir / "ignored", 3), {"output_dir", "solver.iterations"});
  const std::string base = "train --config " + quoted(tiny_config_path()) + " --out " + quoted(run.string()) + sets;

  const Outcome first = run_affctx(base + " --set solver.iterations=5 --set solver.lr=0.0005 --stop-after 3");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_TRUE(contains(first.output, "affcontext_cpu -> " + run.string())) << first.output;
  const YAML::Node resolved = YAML::LoadFile((run / "config.yaml").string());
  EXPECT_DOUBLE_EQ(resolved["solver"]["lr"].as<double>(), 0.0005);  // --set
  EXPECT_EQ(resolved["solver"]["iterations"].as<int>(), 5);
  EXPECT_EQ(resolved["output_dir"].as<std::string>(), run.string());  // --out
  EXPECT_DOUBLE_EQ(resolved["solver"]["momentum"].as<double>(), 0.9);  // base_paper.yaml through base_cpu.yaml
  EXPECT_EQ(resolved["model"]["fc_dim"].as<int>(), 32);
  EXPECT_EQ(CheckpointDir(run).list().size(), 1u);
  EXPECT_EQ(loss_rows(run / "loss.csv").size(), 3u);
  EXPECT_FALSE(fs::exists(run / "weights.h5"));

  const Outcome second = run_affctx(base + " --set solver.iterations=5 --set solver.lr=0.0005 --resume");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_TRUE(contains(second.output, "resuming from")) << second.output;
  EXPECT_TRUE(contains(second.output, "iterations 5/5")) << second.output;
  const auto rows = loss_rows(run / "loss.csv");
  ASSERT_EQ(rows.size(), 5u);
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].front(), static_cast<double>(i + 1));
    EXPECT_LE(rows[i].back(), 0.0005);  // the lr column: warm-up towards 0.0005
  }
  EXPECT_TRUE(fs::exists(run / "weights.h5"));
  EXPECT_TRUE(fs::exists(run / "loss.png"));
}

TEST(TrainCommand, BadOverrideFailsNamingTheKey) {
  TempDir dir;
  const Outcome typo = run_affctx("train --config " + quoted(tiny_config_path()) + " --out " +
                                  quoted((dir / "run").string()) + " --set solver.lr=fast");
  EXPECT_NE(typo.exit_code, 0) << typo.output;
  EXPECT_TRUE(contains(typo.output, "--set solver.lr=fast: solver.lr: expected a number")) << typo.output;
  EXPECT_FALSE(fs::exists(dir / "run" / "loss.csv"));
}

}  // namespace
}  // namespace affctx::train
