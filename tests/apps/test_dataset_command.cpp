// `affctx dataset stats` end to end: progress over the frames of each side while it checks them, then the table.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include "tests/run_affctx.h"
#include "tests/train/temp_dir.h"
#include "tests/train/tiny_run.h"

namespace affctx::apps {
namespace {

namespace fs = std::filesystem;

TEST(DatasetCommand, StatsShowsProgressOverTheFramesOfEachSide) {
  train::TempDir dir;
  const fs::path data = dir / "umd";
  train::write_tiny_dataset(data);  // 17 tools x 2 frames at 160x120
  const auto r = testing::run_affctx("dataset stats --data " + testing::quoted(data.string()) + " --size 160x120");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::smatch train_side, test_side;
  ASSERT_TRUE(std::regex_search(r.output, train_side, std::regex("checking the ([0-9]+) frames of the train side\n")))
      << r.output;
  ASSERT_TRUE(std::regex_search(r.output, test_side, std::regex("checking the ([0-9]+) frames of the test side\n")))
      << r.output;
  EXPECT_EQ(std::stoi(train_side[1]) + std::stoi(test_side[1]), 34);
  // Plain lines off a terminal: the last frame of each side, with the rate.
  for (const std::smatch* side : {&train_side, &test_side}) {
    const std::string n = (*side)[1];
    EXPECT_TRUE(std::regex_search(r.output, std::regex("\nit " + n + "/" + n + " [0-9.e+]+ img/s ETA 00:00\n")))
        << r.output;
  }
  EXPECT_NE(r.output.find("dataset " + data.string() + ", split 'category'"), std::string::npos) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("  all +[0-9]+ +[0-9]+ +34\n"))) << r.output;
}

}  // namespace
}  // namespace affctx::apps
