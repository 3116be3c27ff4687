#include <gtest/gtest.h>

#include "datasets/umd_format.h"

namespace affctx::datasets {
namespace {

TEST(UmdFormat, AffordanceIdsAndNamesFollowThePaperOrder) {
  const auto& names = affordance_names();
  EXPECT_EQ(names[kGrasp], "grasp");
  EXPECT_EQ(names[kWrapGrasp], "wrap-grasp");
  EXPECT_EQ(affordance_id("support"), 6);
  EXPECT_THROW(affordance_id("throw"), std::invalid_argument);
}

TEST(UmdFormat, SeventeenCategoriesWithThePapersAffordanceSets) {
  const auto& categories = umd_categories();
  ASSERT_EQ(categories.size(), 17u);
  int total = 0;
  for (const auto& c : categories) total += c.real_frames;
  EXPECT_EQ(total, 28843);
  const std::array<float, 7> mug = {1, 0, 0, 1, 0, 0, 1}, bowl = {0, 0, 0, 1, 0, 0, 0};
  EXPECT_EQ(category_attributes(category_index("mug")), mug);
  EXPECT_EQ(category_attributes(category_index("bowl")), bowl);
  EXPECT_EQ(category_index("spork"), -1);
}

TEST(UmdFormat, PaperSplitCoversEveryCategoryOnceAndEveryAffordanceOnBothSides) {
  std::array<int, 7> train{}, test{};
  std::set<std::string> seen;
  for (const auto& name : paper_train_categories()) {
    seen.insert(name);
    for (int a : umd_categories()[category_index(name)].affordances) ++train[a - 1];
  }
  for (const auto& name : paper_test_categories()) {
    EXPECT_TRUE(seen.insert(name).second) << name;
    for (int a : umd_categories()[category_index(name)].affordances) ++test[a - 1];
  }
  EXPECT_EQ(seen.size(), 17u);
  for (int a = 0; a < 7; ++a) {
    EXPECT_GT(train[a], 0) << affordance_names()[a + 1];
    EXPECT_GT(test[a], 0) << affordance_names()[a + 1];
  }
}

TEST(UmdFormat, ToolNamesAndFramePaths) {
  const ToolName tool = parse_tool_name("tenderizer_03");
  EXPECT_EQ(tool.category, "tenderizer");
  EXPECT_EQ(tool.instance, 3);
  EXPECT_EQ(tool.str(), "tenderizer_03");
  EXPECT_THROW(parse_tool_name("mug"), std::invalid_argument);
  EXPECT_THROW(parse_tool_name("mug_1"), std::invalid_argument);
  EXPECT_THROW(parse_tool_name("teapot_01"), std::invalid_argument);
  const FramePaths paths = frame_paths("/data", "mug_01", 42);
  EXPECT_EQ(paths.rgb, "/data/tools/mug_01/mug_01_00000042_rgb.jpg");
  EXPECT_EQ(paths.depth, "/data/tools/mug_01/mug_01_00000042_depth.png");
  EXPECT_EQ(paths.label, "/data/tools/mug_01/mug_01_00000042_label.mat");
  EXPECT_EQ(paths.label_rank, "/data/tools/mug_01/mug_01_00000042_label_rank.mat");
}

}  // namespace
}  // namespace affctx::datasets
