// The four train/test splits of the UMD dataset, by name:
//   "category"  the paper's novel-category split. Read from novel_split.txt when the dataset has it (that file
//               is the real dataset's novel-category split, 76/29 tools); otherwise the built-in lists (train
//               bowl, hammer, knife, mallet, mug, scissors, spoon, turner; test the other nine).
//   "instance"  novel instances, from category_split.txt (required).
//   "novel"     novel categories exactly as novel_split.txt says (required).
//   "image"     a seeded random image-wise split; test_fraction of all frames go to test.
// Split files hold lines "<1|2> <tool>_<NN>" (1 = train, 2 = test); blank lines and '#' comments are ignored.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "datasets/frame_index.h"

namespace affctx::datasets {

enum class Side { kTrain, kTest };
Side parse_side(const std::string& text);  // "train" | "test"; throws std::invalid_argument
std::string side_name(Side side);

struct SplitOptions {
  std::string name = "category";
  double image_test_fraction = 0.3;  // "image" only
  uint64_t image_seed = 0;           // "image" only
};

// Tools on each side of a tool-wise split, and where it came from ("<file>" or "built-in category lists").
struct ToolSplit {
  std::set<std::string> train, test;
  std::string source;
};

// Parses a split file. A malformed line, a tool not in known_tools (or not of the 17 categories), or a tool on
// both sides is a std::runtime_error naming the file and line number.
ToolSplit read_split_file(const std::string& path, const std::set<std::string>& known_tools);

// The paper's category lists applied to `tools`.
ToolSplit paper_category_split(const std::vector<std::string>& tools);

// Indices into index.frames of the frames on `side` of the named split (ascending). Throws std::runtime_error for
// an unknown split name, a required split file that is missing, or a fraction outside [0, 1].
std::vector<size_t> select_split(const std::string& root, const FrameIndex& index, const SplitOptions& options,
                                 Side side);

}  // namespace affctx::datasets
