// Where a dataset came from: `affctx synth` leaves a marker file at the dataset root so that every result computed
// on it (tables, eval reports) can say "synthetic" instead of passing for real UMD numbers.
#pragma once

#include <string>

namespace affctx::datasets {

constexpr const char* kSyntheticMarkerFile = "SYNTHETIC.txt";

// Whether `root` (a dataset root, as resolve_dataset_root gives) was written by the synthetic generator.
bool is_synthetic_dataset(const std::string& root);

// Writes the marker with a one-paragraph description (generator settings), atomically.
void write_synthetic_marker(const std::string& root, const std::string& description);

}  // namespace affctx::datasets
