// Where a dataset came from: `affctx synth` leaves a marker file at the dataset root so that every result computed
// on it (tables, eval reports) can say "synthetic" instead of passing for real UMD numbers.
#pragma once

#include <string>

namespace affctx::datasets {

constexpr const char* kSyntheticMarkerFile = "SYNTHETIC.txt";

// Whether `root` (a dataset root, as resolve_dataset_root gives) was written by the synthetic generator.
bool is_synthetic_dataset(const std::string& root);

// Whether `root` is recognisably the real UMD part-affordance dataset: no synthetic marker, the 105 tool folders
// under tools/, and for each of the 17 categories the real dataset's number of frames (its *_rgb.jpg files; umd_categories()).
// Anything else in the UMD format (an independently rendered set, a subset) is "UMD-format data", not real UMD.
bool is_real_umd_dataset(const std::string& root);

// The words results use for the data at `root`: "synthetic", "real UMD" or "UMD-format" (data_kind_of's kinds
// "synthetic", "umd", "umd_format").
std::string data_kind_of(const std::string& root);
std::string data_kind_words(const std::string& kind);
// Whether `kind` is one of data_kind_of's kinds.
bool is_data_kind(const std::string& kind);

// Writes the marker with a one-paragraph description (generator settings), atomically.
void write_synthetic_marker(const std::string& root, const std::string& description);

}  // namespace affctx::datasets
