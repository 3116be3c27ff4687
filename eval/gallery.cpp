#include "eval/gallery.h"

#include <unistd.h>

#include <algorithm>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <utility>

#include "core/atomic_file.h"
#include "eval/report.h"

namespace affctx::eval {
namespace {

namespace fs = std::filesystem;

// Fills a new folder beside `dir`, then swaps it in: a reader sees the old folder or the complete new one (or,
// between the two renames, none), never files of both.
void replace_folder(const fs::path& dir, const std::function<void(const fs::path& filling)>& fill) {
  const std::string tag = std::to_string(::getpid()) + "." + dir.filename().string();
  const fs::path filling = dir.parent_path() / (".tmp." + tag), old = dir.parent_path() / (".old." + tag);
  std::error_code ignored;
  fs::remove_all(filling, ignored);  // left by a crashed run of this pid
  std::error_code ec;
  fs::create_directories(filling, ec);
  if (ec) throw std::runtime_error("cannot create " + filling.string() + ": " + ec.message());
  try {
    fill(filling);
  } catch (...) {
    fs::remove_all(filling, ignored);
    throw;
  }
  const bool had_old = fs::exists(dir);
  if (had_old) {
    fs::remove_all(old, ignored);
    fs::rename(dir, old, ec);
    if (ec) {
      fs::remove_all(filling, ignored);
      throw std::runtime_error("cannot move the old " + dir.string() + " aside: " + ec.message());
    }
  }
  fs::rename(filling, dir, ec);
  if (ec) {
    if (had_old) fs::rename(old, dir, ignored);
    fs::remove_all(filling, ignored);
    throw std::runtime_error("cannot move " + filling.string() + " onto " + dir.string() + ": " + ec.message());
  }
  if (had_old) fs::remove_all(old, ignored);
}

std::string gallery_file(const std::string& id) { return "gallery/" + image_file_name(id) + ".jpg"; }

}  // namespace

std::vector<GalleryPick> pick_gallery(const std::vector<ImageScores>& scores) {
  std::vector<GalleryPick> picks;
  for (int a = 0; a < kNumAffordances; ++a) {
    std::vector<size_t> order;
    for (size_t i = 0; i < scores.size(); ++i)
      if (scores[i].fmeasure[a]) order.push_back(i);
    if (order.empty()) continue;
    // Stable: equal scores stay in frame order.
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t l, size_t r) { return *scores[l].fmeasure[a] < *scores[r].fmeasure[a]; });
    const size_t n = order.size();
    for (const auto& [pick, at] : {std::pair<const char*, size_t>{"best", n - 1}, {"median", (n - 1) / 2},
                                   {"worst", 0}})
      picks.push_back({a, pick, order[at], *scores[order[at]].fmeasure[a]});
  }
  return picks;
}

std::vector<size_t> gallery_frames(const std::vector<GalleryPick>& picks) {
  std::vector<size_t> frames;
  for (const GalleryPick& p : picks) frames.push_back(p.frame);
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

nlohmann::json write_gallery(const fs::path& eval_dir, const std::vector<GalleryPick>& picks,
                             const std::vector<ImageScores>& scores, const std::map<size_t, cv::Mat>& strips) {
  nlohmann::json entries = nlohmann::json::array();
  for (const GalleryPick& p : picks) {
    if (p.frame >= scores.size())
      throw std::invalid_argument("write_gallery: frame " + std::to_string(p.frame) + " of " +
                                  std::to_string(scores.size()));
    const std::string& id = scores[p.frame].id;
    const auto strip = strips.find(p.frame);
    if (strip == strips.end() || strip->second.empty())
      throw std::invalid_argument("write_gallery: no picture of frame " + std::to_string(p.frame) + " (" + id + ")");
    entries.push_back({{"affordance", std::string(affordance_keys()[p.affordance])}, {"pick", p.pick},
                       {"image", id}, {"fmeasure", p.fmeasure}, {"file", gallery_file(id)}});
  }
  // Without the old json while the folder changes, a reader never takes old entries to the new files.
  std::error_code ignored;
  fs::remove(eval_dir / "gallery.json", ignored);
  replace_folder(eval_dir / "gallery", [&](const fs::path& folder) {
    for (const size_t frame : gallery_frames(picks)) {
      const std::string& id = scores[frame].id;
      std::vector<uint8_t> jpeg;
      if (!cv::imencode(".jpg", strips.at(frame), jpeg, {cv::IMWRITE_JPEG_QUALITY, 90}))
        throw std::runtime_error("cannot encode the gallery picture of " + id + " as JPEG");
      write_file_atomically(folder / fs::path(gallery_file(id)).filename(),
                            std::string_view(reinterpret_cast<const char*>(jpeg.data()), jpeg.size()));
    }
  });
  const nlohmann::json gallery = {{"format", "affctx-gallery-1"}, {"entries", entries}};
  write_file_atomically(eval_dir / "gallery.json", gallery.dump(2) + "\n");
  return gallery;
}

bool remove_gallery(const fs::path& eval_dir) {
  std::error_code ec;
  const bool had_json = fs::remove(eval_dir / "gallery.json", ec);
  if (ec) throw std::runtime_error("cannot remove " + (eval_dir / "gallery.json").string() + ": " + ec.message());
  const auto removed = fs::remove_all(eval_dir / "gallery", ec);
  if (ec) throw std::runtime_error("cannot remove " + (eval_dir / "gallery").string() + ": " + ec.message());
  return had_json || removed > 0;
}

}  // namespace affctx::eval
