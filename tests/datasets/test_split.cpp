#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "datasets/split.h"
#include "synth/synth.h"
#include "datasets/umd_dataset.h"
#include "temp_dir.h"

namespace affctx::datasets {
namespace {

using testing::TempDir;

// 17 categories x 3 tools x 2 frames of 32x24, shared by the tests of this file.
class SplitTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    SynthOptions options;
    options.out = dir_->path();
    options.tools_per_category = 3;
    options.frames_per_tool = 2;
    options.width = 32;
    options.height = 24;
    options.contact_sheet = false;
    synthesize_dataset(options);
    index_ = new FrameIndex(index_frames(dir_->path(), false));
  }
  static void TearDownTestSuite() {
    delete index_;
    delete dir_;
  }
  static std::set<std::string> tools_of(const std::vector<size_t>& frames) {
    std::set<std::string> tools;
    for (size_t i : frames) tools.insert(index_->frames[i].tool);
    return tools;
  }
  static std::set<std::string> categories_of(const std::vector<size_t>& frames) {
    std::set<std::string> categories;
    for (size_t i : frames) categories.insert(index_->frames[i].category);
    return categories;
  }
  static TempDir* dir_;
  static FrameIndex* index_;
};
TempDir* SplitTest::dir_ = nullptr;
FrameIndex* SplitTest::index_ = nullptr;

TEST_F(SplitTest, IndexFindsEveryFrame) {
  EXPECT_EQ(index_->tools.size(), 51u);
  EXPECT_EQ(index_->frames.size(), 102u);
  EXPECT_EQ(index_->frames.front().id, "bowl_01_00000001");
  EXPECT_EQ(index_->frames.back().id, "turner_03_00000002");
}

TEST_F(SplitTest, CategorySplitIsThePapersCategoryLists) {
  const auto train = select_split(dir_->path(), *index_, {"category"}, Side::kTrain);
  const auto test = select_split(dir_->path(), *index_, {"category"}, Side::kTest);
  const auto& paper_train = paper_train_categories();
  const auto& paper_test = paper_test_categories();
  EXPECT_EQ(categories_of(train), std::set<std::string>(paper_train.begin(), paper_train.end()));
  EXPECT_EQ(categories_of(test), std::set<std::string>(paper_test.begin(), paper_test.end()));
  EXPECT_EQ(train.size(), 8u * 3 * 2);
  EXPECT_EQ(test.size(), 9u * 3 * 2);

  // Without novel_split.txt the built-in lists give the same split.
  TempDir copy;
  std::filesystem::copy(dir_->path(), copy.path(), std::filesystem::copy_options::recursive);
  std::filesystem::remove(copy / kNovelSplitFile);
  EXPECT_EQ(select_split(copy.path(), *index_, {"category"}, Side::kTrain), train);
  EXPECT_EQ(select_split(copy.path(), *index_, {"category"}, Side::kTest), test);
  EXPECT_THROW(select_split(copy.path(), *index_, {"novel"}, Side::kTest), std::runtime_error);
}

TEST_F(SplitTest, InstanceSplitHasEveryCategoryOnBothSidesAndNoSharedTool) {
  const auto train = select_split(dir_->path(), *index_, {"instance"}, Side::kTrain);
  const auto test = select_split(dir_->path(), *index_, {"instance"}, Side::kTest);
  EXPECT_EQ(categories_of(train).size(), 17u);
  EXPECT_EQ(categories_of(test).size(), 17u);
  const auto train_tools = tools_of(train), test_tools = tools_of(test);
  for (const auto& tool : test_tools) {
    EXPECT_EQ(train_tools.count(tool), 0u) << tool;
    EXPECT_EQ(tool.substr(tool.size() - 2), "03");  // the generator keeps the last instance for test
  }
  EXPECT_EQ(train.size() + test.size(), index_->frames.size());
}

TEST_F(SplitTest, NovelSplitFollowsItsFile) {
  const auto test = select_split(dir_->path(), *index_, {"novel"}, Side::kTest);
  const auto& paper_test = paper_test_categories();
  EXPECT_EQ(categories_of(test), std::set<std::string>(paper_test.begin(), paper_test.end()));
}

TEST_F(SplitTest, ImageSplitIsSeededDisjointAndComplete) {
  SplitOptions options{"image", 0.25, 7};
  const auto train = select_split(dir_->path(), *index_, options, Side::kTrain);
  const auto test = select_split(dir_->path(), *index_, options, Side::kTest);
  EXPECT_EQ(test.size(), 26u);  // round(0.25 * 102)
  EXPECT_EQ(train.size() + test.size(), index_->frames.size());
  std::set<size_t> all(train.begin(), train.end());
  for (size_t i : test) EXPECT_TRUE(all.insert(i).second) << "frame on both sides";
  EXPECT_EQ(select_split(dir_->path(), *index_, options, Side::kTest), test);
  options.image_seed = 8;
  EXPECT_NE(select_split(dir_->path(), *index_, options, Side::kTest), test);
  options.image_test_fraction = 1.5;
  EXPECT_THROW(select_split(dir_->path(), *index_, options, Side::kTest), std::runtime_error);
  EXPECT_THROW(select_split(dir_->path(), *index_, {"by-colour"}, Side::kTest), std::runtime_error);
}

// The error message of reading a split file with these contents.
std::string split_file_error(const std::string& contents) {
  TempDir dir;
  const std::string path = dir / "split.txt";
  std::ofstream(path) << contents;
  try {
    read_split_file(path, {"mug_01", "mug_02", "knife_01"});
  } catch (const std::exception& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    return message;
  }
  return "";
}

TEST(SplitFile, ErrorsNameTheFileAndLine) {
  EXPECT_NE(split_file_error("1 mug_01\n2 spork_01\n").find("line 2"), std::string::npos);
  EXPECT_NE(split_file_error("1 mug_01\n\n1 knife_07\n").find("line 3: unknown tool 'knife_07'"),
            std::string::npos);
  EXPECT_NE(split_file_error("1 mug_01\n2 mug_02\n2 mug_01\n").find("line 3: tool 'mug_01' is on both sides"),
            std::string::npos);
  EXPECT_NE(split_file_error("3 mug_01\n").find("line 1"), std::string::npos);
  EXPECT_NE(split_file_error("1 mug_01 extra\n").find("line 1"), std::string::npos);
  EXPECT_EQ(split_file_error("# comment\n1 mug_01\n2 mug_02 # the second mug\n"), "");
}

}  // namespace
}  // namespace affctx::datasets
