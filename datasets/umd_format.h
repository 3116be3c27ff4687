// The UMD part-affordance dataset's categories and on-disk layout (Myers et al. 2015), shared by datasets/, eval/
// and robot/: the 17 tool categories with their affordance sets (the affordance vocabulary itself is
// core/affordance.h), the paper's novel-category split, and the file names of one frame. Nothing here touches the
// disk.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/affordance.h"

namespace affctx::datasets {

// Affordance ids as stored in label.mat (0 = background) and, minus one, as the index into attribute vectors and
// label_rank.mat's third dimension.

// The real dataset's frame size; the loader checks it unless told otherwise.
constexpr int kUmdWidth = 640;
constexpr int kUmdHeight = 480;

// One tool category: its name, the affordances its parts carry (label ids, ascending) and the number of frames
// of the real dataset (for tables that compare against the paper).
struct CategoryInfo {
  std::string name;
  std::vector<int> affordances;
  int real_frames = 0;
};
// The 17 categories in alphabetical order (bowl .. turner).
const std::vector<CategoryInfo>& umd_categories();
// Index into umd_categories(), or -1 when `name` is not one of the 17.
int category_index(const std::string& name);
// The attribute vector of a category: entry k-1 is 1 when affordance k is among its affordances.
std::array<float, kNumAffordances> category_attributes(int category);

// The paper's evaluation split (novel categories): train on these 8 categories, test on the other 9.
const std::vector<std::string>& paper_train_categories();
const std::vector<std::string>& paper_test_categories();

// A tool instance "<category>_<NN>", e.g. "mug_01".
struct ToolName {
  std::string category;
  int instance = 0;
  std::string str() const;  // "mug_01"
};
// Parses "mug_01" (the category may contain no digits; NN is two or more digits); throws std::invalid_argument
// naming the text when it is not of that form or the category is not one of the 17.
ToolName parse_tool_name(const std::string& text);

// The four files of one frame, under <root>/tools/<tool>/.
struct FramePaths {
  std::string rgb;         // <tool>_<frame:08d>_rgb.jpg        640x480 colour
  std::string depth;       // <tool>_<frame:08d>_depth.png      640x480 16-bit, millimetres, 0 = missing
  std::string label;       // <tool>_<frame:08d>_label.mat      gt_label: uint8 480x640, 0..7
  std::string label_rank;  // <tool>_<frame:08d>_label_rank.mat gt_label: 480x640x7 ranks, 0 = absent, 1 = top
};
// "mug_01_00000042"
std::string frame_stem(const std::string& tool, int frame);
FramePaths frame_paths(const std::string& root, const std::string& tool, int frame);

// The file beside a UMD-named colour image: "<stem>_rgb.jpg" (or .png) with `suffix` ("_depth.png",
// "_scene.json") -> "<stem><suffix>" in the same folder; empty when the name does not end in _rgb.jpg / _rgb.png.
std::string beside_rgb(const std::string& rgb_path, const std::string& suffix);

// File names at the dataset root.
constexpr const char* kInstanceSplitFile = "category_split.txt";  // novel-instance split (despite its name)
constexpr const char* kNovelSplitFile = "novel_split.txt";        // novel-category split
constexpr const char* kCategoriesFile = "tool_categories.txt";
constexpr const char* kToolsDir = "tools";

// The dataset root under `dir`: `dir` itself when it holds tools/, else dir/part-affordance-dataset when that
// holds tools/; throws std::runtime_error naming `dir` when neither does.
std::string resolve_dataset_root(const std::string& dir);

}  // namespace affctx::datasets
