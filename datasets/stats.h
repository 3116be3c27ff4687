// Dataset statistics in the layout of the paper's "Images per Affordance" table: for each side of a split,
// frames per category and frames per affordance (a frame counts for every affordance its label map holds).
#pragma once

#include <array>
#include <iosfwd>
#include <string>
#include <vector>

#include "datasets/umd_dataset.h"

namespace affctx::datasets {

struct SideStats {
  std::string side;                       // "train" / "test"
  std::vector<int> frames_per_category;   // indexed like umd_categories()
  std::array<int, 7> frames_per_affordance{};
  int frames = 0;                         // frames that passed every check
  std::vector<std::string> bad;           // with skip_bad: one message per frame that failed a check
};

// Reads and checks all four files of every frame (in parallel), with progress over the frames on `log` (nullptr:
// quiet). Without skip_bad, the first bad frame throws its BadFrameError; with it, bad frames are counted in `bad`
// and recorded in the dataset's summary.
SideStats compute_side_stats(const UmdDataset& dataset, std::ostream* log = nullptr);

// The table: one row per category and per affordance, one column per side, totals last.
std::string format_stats(const std::vector<SideStats>& sides);

}  // namespace affctx::datasets
