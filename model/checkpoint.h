// A run's checkpoint folder: DIR/checkpoints/ckpt_<iteration:08d>.h5, each a weights file (model/weights_io.h) with
// the network's tensors, the optimizer state and string metadata (the iteration is always stored). Each save is
// atomic and prunes all but the newest `keep_last` files; latest() skips an unreadable newest file (a truncated
// write, a full disk) with a warning, so an interrupted save never costs the previous checkpoint.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "model/weights_io.h"

namespace affctx {
namespace train {

struct Checkpoint {
  int64_t iteration = 0;
  NamedTensors tensors;
  NamedTensors optimizer;
  std::map<std::string, std::string> metadata;  // includes "iteration"
  std::filesystem::path path;
};

class CheckpointDir {
 public:
  // `run_dir` is the run's output folder; checkpoints go to run_dir/checkpoints (created on first save).
  // keep_last >= 1.
  explicit CheckpointDir(std::filesystem::path run_dir, int keep_last = 3);

  // Writes the checkpoint of `iteration` atomically and removes the oldest ones beyond keep_last. Returns its path.
  std::filesystem::path save(int64_t iteration, const NamedTensors& tensors, const NamedTensors& optimizer,
                             std::map<std::string, std::string> metadata = {});
  // Checkpoint files present, oldest first (by iteration in the name; stray temp files are not listed).
  std::vector<std::filesystem::path> list() const;
  // The newest checkpoint that reads completely, or nullopt when there is none. Each unreadable newer file is
  // reported on `warnings` (nullptr: silent) and skipped.
  std::optional<Checkpoint> load_latest(std::ostream* warnings) const;
  // Reads one checkpoint; throws std::runtime_error naming the file when it is unreadable.
  static Checkpoint load(const std::filesystem::path& path);

  const std::filesystem::path& folder() const { return folder_; }
  std::filesystem::path path_for(int64_t iteration) const;

 private:
  std::filesystem::path folder_;
  int keep_last_;
};

}  // namespace train
}  // namespace affctx
