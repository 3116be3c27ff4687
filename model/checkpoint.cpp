#include "model/checkpoint.h"

#include <algorithm>
#include <cstdio>
#include <ostream>
#include <regex>
#include <stdexcept>

namespace affctx {
namespace train {
namespace {

// Returns the iteration encoded in a checkpoint file name, or -1 for any other file.
int64_t iteration_of(const std::filesystem::path& file) {
  static const std::regex pattern(R"(ckpt_(\d{8,})\.h5)");
  std::smatch match;
  const std::string name = file.filename().string();
  if (!std::regex_match(name, match, pattern)) return -1;
  return std::stoll(match[1].str());
}

}  // namespace

CheckpointDir::CheckpointDir(std::filesystem::path run_dir, int keep_last)
    : folder_(std::move(run_dir) / "checkpoints"), keep_last_(keep_last) {
  if (keep_last_ < 1) throw std::invalid_argument("checkpoints: keep_last must be >= 1");
}

std::filesystem::path CheckpointDir::path_for(int64_t iteration) const {
  char name[32];
  std::snprintf(name, sizeof(name), "ckpt_%08lld.h5", static_cast<long long>(iteration));
  return folder_ / name;
}

std::filesystem::path CheckpointDir::save(int64_t iteration, const NamedTensors& tensors,
                                          const NamedTensors& optimizer, std::map<std::string, std::string> metadata) {
  if (iteration < 0) throw std::invalid_argument("checkpoints: negative iteration");
  std::filesystem::create_directories(folder_);
  metadata["iteration"] = std::to_string(iteration);
  const std::filesystem::path path = path_for(iteration);
  save_weights(path, WeightsFile{tensors, optimizer, metadata});
  std::vector<std::filesystem::path> files = list();
  for (size_t i = 0; i + static_cast<size_t>(keep_last_) < files.size(); ++i) std::filesystem::remove(files[i]);
  return path;
}

std::vector<std::filesystem::path> CheckpointDir::list() const {
  std::vector<std::pair<int64_t, std::filesystem::path>> found;
  if (std::filesystem::is_directory(folder_)) {
    for (const auto& entry : std::filesystem::directory_iterator(folder_)) {
      const int64_t iteration = iteration_of(entry.path());
      if (iteration >= 0 && entry.is_regular_file()) found.emplace_back(iteration, entry.path());
    }
  }
  std::sort(found.begin(), found.end());
  std::vector<std::filesystem::path> out;
  for (auto& [iteration, path] : found) out.push_back(path);
  return out;
}

Checkpoint CheckpointDir::load(const std::filesystem::path& path) {
  WeightsFile contents = read_weights(path);
  Checkpoint checkpoint;
  auto it = contents.attributes.find("iteration");
  if (it == contents.attributes.end()) throw std::runtime_error(path.string() + ": no 'iteration' attribute");
  try {
    checkpoint.iteration = std::stoll(it->second);
  } catch (const std::exception&) {
    throw std::runtime_error(path.string() + ": bad 'iteration' attribute \"" + it->second + "\"");
  }
  checkpoint.tensors = std::move(contents.tensors);
  checkpoint.optimizer = std::move(contents.optimizer);
  checkpoint.metadata = std::move(contents.attributes);
  checkpoint.path = path;
  return checkpoint;
}

std::optional<Checkpoint> CheckpointDir::load_latest(std::ostream* warnings) const {
  std::vector<std::filesystem::path> files = list();
  for (auto it = files.rbegin(); it != files.rend(); ++it) {
    try {
      return load(*it);
    } catch (const std::exception& e) {
      if (warnings) *warnings << "warning: skipping unreadable checkpoint: " << e.what() << "\n";
    }
  }
  return std::nullopt;
}

}  // namespace train
}  // namespace affctx
