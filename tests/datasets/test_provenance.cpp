// What results call their data: "synthetic" (the generator's marker), "real UMD" only for a folder that is
// recognisably the real dataset (105 tools, the real frame count of every category), "UMD-format" otherwise.
#include <gtest/gtest.h>

#include <fstream>

#include "datasets/provenance.h"
#include "datasets/umd_format.h"
#include "temp_dir.h"

namespace affctx::datasets {
namespace {

namespace fs = std::filesystem;

// Empty files named like the real dataset's colour frames: `tools` tool folders, the real frame counts.
void write_skeleton(const fs::path& root, int tools, int frame_offset = 0) {
  const std::vector<CategoryInfo>& categories = umd_categories();
  std::vector<int> per_category(categories.size(), tools / static_cast<int>(categories.size()));
  for (int i = 0; i < tools % static_cast<int>(categories.size()); ++i) ++per_category[i];
  for (size_t c = 0; c < categories.size(); ++c) {
    const int frames = categories[c].real_frames + (c == 0 ? frame_offset : 0);
    for (int t = 0; t < per_category[c]; ++t) {
      const std::string tool = categories[c].name + "_" + (t < 9 ? "0" : "") + std::to_string(t + 1);
      fs::create_directories(root / "tools" / tool);
      for (int f = t; f < frames; f += per_category[c])
        std::ofstream(root / "tools" / tool / (frame_stem(tool, f + 1) + "_rgb.jpg"));
    }
  }
}

TEST(Provenance, OnlyTheRealDatasetsToolsAndFrameCountsAreRealUmd) {
  testing::TempDir real, rendered, short_by_one, synthetic;
  write_skeleton(real.path(), 105);
  EXPECT_TRUE(is_real_umd_dataset(real.path()));
  EXPECT_EQ(data_kind_of(real.path()), "umd");
  EXPECT_EQ(data_kind_words(data_kind_of(real.path())), "real UMD");

  write_skeleton(rendered.path(), 51);  // an independently rendered set in the same format: 3 tools a category
  EXPECT_EQ(data_kind_of(rendered.path()), "umd_format");
  EXPECT_EQ(data_kind_words("umd_format"), "UMD-format");
  write_skeleton(short_by_one.path(), 105, -1);  // one bowl frame missing
  EXPECT_EQ(data_kind_of(short_by_one.path()), "umd_format");

  write_skeleton(synthetic.path(), 51);  // the marker decides, whatever the folder holds
  std::ofstream(fs::path(synthetic.path()) / kSyntheticMarkerFile) << "generated\n";
  EXPECT_EQ(data_kind_of(synthetic.path()), "synthetic");
}

}  // namespace
}  // namespace affctx::datasets
