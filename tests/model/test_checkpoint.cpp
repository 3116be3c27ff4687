// Checkpoint folder: naming, keep-last-K, and an interrupted or corrupt newest checkpoint never hides the previous.
#include <gtest/gtest.h>

#include <sstream>

#include "tests/train/temp_dir.h"
#include "model/checkpoint.h"

namespace affctx {
namespace train {
namespace {

NamedTensors weights(float value) { return {{"layer.weight", Tensor({2, 3}, value)}, {"layer.bias", Tensor({3}, value)}}; }

TEST(CheckpointDir, SavesNamedFilesAndKeepsTheLastK) {
  TempDir dir;
  CheckpointDir checkpoints(dir.path(), 2);
  for (int64_t iteration : {100, 200, 300}) {
    const auto path = checkpoints.save(iteration, weights(float(iteration)), {{"layer.weight", Tensor({2, 3}, 1.0f)}},
                                       {{"rng", "state-" + std::to_string(iteration)}});
    EXPECT_TRUE(std::filesystem::exists(path));
  }
  const auto files = checkpoints.list();
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].filename(), "ckpt_00000200.h5");
  EXPECT_EQ(files[1].filename(), "ckpt_00000300.h5");
  EXPECT_FALSE(std::filesystem::exists(dir / "checkpoints/ckpt_00000100.h5"));

  const auto latest = checkpoints.load_latest(nullptr);
  ASSERT_TRUE(latest.has_value());
  EXPECT_EQ(latest->iteration, 300);
  EXPECT_EQ(latest->metadata.at("rng"), "state-300");
  EXPECT_EQ(latest->tensors.size(), 2u);
  EXPECT_EQ(latest->optimizer.size(), 1u);
  EXPECT_EQ(latest->tensors[0].second[0], 300.0f);
}

TEST(CheckpointDir, EmptyFolderHasNoLatest) {
  TempDir dir;
  EXPECT_FALSE(CheckpointDir(dir.path()).load_latest(nullptr).has_value());
}

TEST(CheckpointDir, TruncatedOrGarbageNewestIsSkippedWithAWarning) {
  TempDir dir;
  CheckpointDir checkpoints(dir.path(), 5);
  checkpoints.save(100, weights(1.0f), {});
  const auto second = checkpoints.save(200, weights(2.0f), {});
  // A write cut short: half of a real checkpoint where the newest should be.
  const std::string bytes = read_text(second);
  write_text(second, bytes.substr(0, bytes.size() / 3));
  write_text(checkpoints.path_for(300), "garbage");
  // A temp file left by a killed writer is never taken for a checkpoint.
  write_text(checkpoints.folder() / "ckpt_00000400.h5.tmp.123", "partial");

  std::ostringstream warnings;
  const auto latest = checkpoints.load_latest(&warnings);
  ASSERT_TRUE(latest.has_value());
  EXPECT_EQ(latest->iteration, 100);
  EXPECT_EQ(latest->tensors[0].second[0], 1.0f);
  EXPECT_NE(warnings.str().find("ckpt_00000300.h5"), std::string::npos) << warnings.str();
  EXPECT_NE(warnings.str().find("ckpt_00000200.h5"), std::string::npos) << warnings.str();
  EXPECT_THROW(CheckpointDir::load(second), std::runtime_error);
}

TEST(CheckpointDir, AFailedSaveLeavesThePreviousCheckpointReadable) {
  TempDir dir;
  CheckpointDir checkpoints(dir.path(), 3);
  checkpoints.save(100, weights(1.0f), {});
  NamedTensors broken = {{"a", Tensor({1})}, {"a", Tensor({1})}};  // fails mid-write (duplicate name)
  EXPECT_THROW(checkpoints.save(200, broken, {}), std::runtime_error);
  EXPECT_EQ(checkpoints.list().size(), 1u);
  const auto latest = checkpoints.load_latest(nullptr);
  ASSERT_TRUE(latest.has_value());
  EXPECT_EQ(latest->iteration, 100);
  for (const auto& entry : std::filesystem::directory_iterator(checkpoints.folder()))
    EXPECT_EQ(entry.path().filename(), "ckpt_00000100.h5");
}

}  // namespace
}  // namespace train
}  // namespace affctx
