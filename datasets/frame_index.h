// The frames of a UMD dataset on disk: every tools/<tool>_<NN>/<tool>_<NN>_<frame>_{rgb.jpg, depth.png, label.mat,
// label_rank.mat}, found by listing the folders (no file is decoded here).
#pragma once

#include <string>
#include <vector>

namespace affctx::datasets {

struct FrameRecord {
  std::string id;        // "mug_01_00000042"
  std::string tool;      // "mug_01"
  std::string category;  // "mug"
  int category_index = 0;
  int frame = 0;  // the frame number in the file name
};

struct FrameIndex {
  std::vector<FrameRecord> frames;      // sorted by tool, then frame number
  std::vector<std::string> tools;       // every tool folder found, sorted
  std::vector<std::string> incomplete;  // "<file>: missing" for frames skipped because a companion is absent
};

// Lists the frames under root/tools. A tool folder whose name is not <category>_<NN> of the 17 categories, or a
// frame missing one of its four files, is an error naming it; with skip_bad it is skipped and
// reported in `incomplete` instead. Throws std::runtime_error when root/tools cannot be listed.
FrameIndex index_frames(const std::string& root, bool skip_bad);

}  // namespace affctx::datasets
