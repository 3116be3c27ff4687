#include "datasets/umd_dataset.h"

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "datasets/cache.h"

namespace affctx::datasets {

UmdDataset::UmdDataset(DatasetOptions options) : options_(std::move(options)) {
  root_ = resolve_dataset_root(options_.root);
  FrameIndex index = index_frames(root_, options_.skip_bad);
  bad_frames_ = index.incomplete;
  for (size_t i : select_split(root_, index, options_.split, options_.side)) frames_.push_back(index.frames[i]);
}

std::string UmdDataset::open_cache() const {
  if (options_.cache_dir.empty()) return {};
  std::call_once(cache_once_, [this] {
    std::vector<CacheEntry> needed;
    const bool zoomed = options_.side == Side::kTrain && options_.object_zoom > 1.f;
    for (size_t i = 0; i < frames_.size(); ++i) {
      const std::string stamp = sources_stamp(i);
      for (bool zoom : {false, true}) {
        if (zoom && !zoomed) continue;
        needed.push_back({cache_id(i, zoom), stamp, [this, i, zoom]() -> std::optional<UmdSample> {
          try {
            return preprocess_frame(i, zoom);
          } catch (const BadFrameError&) {
            return std::nullopt;  // get() reports it, as without a cache
          }
        }});
      }
    }
    CacheOptions options;
    options.deflate_level = options_.cache_deflate;
    cache_ = std::make_unique<SampleCache>(options_.cache_dir, cache_key(), needed, options);
  });
  return cache_->path();
}

UmdDataset::~UmdDataset() = default;

std::string UmdDataset::cache_key() const {
  std::error_code error;
  const auto canonical = std::filesystem::weakly_canonical(root_, error);
  std::ostringstream key;
  const PreprocessOptions& p = options_.preprocess;
  key << "affctx-umd-sample-v1 root=" << (error ? root_ : canonical.string()) << " shorter_side=" << p.shorter_side
      << " max_side=" << p.max_side << " depth=" << depth_mode_name(p.depth_mode);
  if (p.depth_mode == DepthMode::kFixed) key << " range_mm=" << p.fixed_min_mm << ".." << p.fixed_max_mm;
  if (p.depth_mode == DepthMode::kTable) {
    // The fit's version: samples preprocessed by an earlier fit (support_plane_v1 replaced a least-squares table
    // plane over pixel coordinates) are not reused.
    const CameraIntrinsics& k = p.intrinsics;
    key << " table_max_height_mm=" << p.table_max_height_mm << " fit=support_plane_v1" << std::setprecision(10)
        << " intrinsics=" << k.fx << "," << k.fy << "," << k.cx << "," << k.cy;
  }
  key << " size=" << options_.expected_width << "x" << options_.expected_height;
  return key.str();
}

UmdSample UmdDataset::preprocess_frame(size_t i, bool zoom) const {
  const FrameRecord& record = frames_.at(i);
  const FramePaths paths = frame_paths(root_, record.tool, record.frame);
  const RawFrame raw = read_raw_frame(paths, options_.expected_width, options_.expected_height);

  UmdSample sample;
  sample.id = cache_id(i, zoom);
  sample.category = record.category;
  sample.category_index = record.category_index;
  bool table_found = true;
  // Depth is normalised over the whole frame (the support plane needs it), then the window is cut out.
  const cv::Mat input = make_rgbd_input(raw.bgr, raw.depth, options_.preprocess, &table_found);
  if (!table_found)
    std::cerr << "affctx: warning: " << paths.depth << ": no support plane found in the depth (too few valid "
              << "pixels, or none on a plane facing the camera); its depth channel is 0\n";
  const Box frame_box = tight_box(raw.label);
  const cv::Rect window = zoom_window(frame_box, raw.bgr.cols, raw.bgr.rows, zoom ? options_.object_zoom : 0.f);
  const cv::Mat label = raw.label(window);
  sample.original_width = window.width;
  sample.original_height = window.height;
  // The window holds the whole box (zoom_window), so the box in the window is the frame's, shifted.
  const Box original_box = {frame_box[0] - window.x, frame_box[1] - window.y, frame_box[2] - window.x,
                            frame_box[3] - window.y};
  sample.attributes = attributes_present(label);

  NetworkInput network = network_input(input(window), options_.preprocess);
  sample.scale = network.scale;
  sample.image = std::move(network.image);
  const cv::Size size = network.size;
  sample.label = resize_labels(label, size);
  for (const cv::Mat& rank : raw.ranks) sample.ranks.push_back(resize_labels(rank(window), size));
  // The box comes from the full-resolution label, scaled: exact, where the nearest-neighbour map is not.
  sample.box = scale_box(original_box, sample.scale);
  return sample;
}

std::string UmdDataset::sources_stamp(size_t i) const {
  const FrameRecord& record = frames_.at(i);
  const FramePaths paths = frame_paths(root_, record.tool, record.frame);
  return source_stamp({paths.rgb, paths.depth, paths.label, paths.label_rank});
}

std::string UmdDataset::cache_id(size_t i, bool zoom) const {
  return zoom ? zoomed_id(frames_.at(i).id) : frames_.at(i).id;
}

std::string UmdDataset::zoomed_id(const std::string& id) const {
  std::ostringstream out;
  out << id << "@zoom" << options_.object_zoom;
  return out.str();
}

UmdSample UmdDataset::get(size_t i, bool flip, bool zoom) const {
  if (zoom && !(options_.object_zoom > 1.f))
    throw std::invalid_argument("UmdDataset::get: a zoomed sample needs object_zoom > 1");
  std::optional<UmdSample> cached;
  if (!options_.cache_dir.empty()) {
    open_cache();
    cached = cache_->load(cache_id(i, zoom), sources_stamp(i));
  }
  // Not in the cache (changed since the fill, a bad frame, a zoom the fill did not make), or no cache: made here.
  UmdSample sample = cached ? std::move(*cached) : preprocess_frame(i, zoom);
  return flip ? flip_sample(sample) : sample;
}

FullResolutionLabels UmdDataset::full_resolution_labels(size_t i, bool flip) const {
  const FrameRecord& record = frames_.at(i);
  const FramePaths paths = frame_paths(root_, record.tool, record.frame);
  FullResolutionLabels labels;
  labels.label = read_label_file(paths.label, options_.expected_width, options_.expected_height);
  labels.ranks = read_rank_file(paths.label_rank, options_.expected_width, options_.expected_height);
  if (flip) {
    cv::flip(labels.label, labels.label, 1);
    for (auto& rank : labels.ranks) cv::flip(rank, rank, 1);
  }
  labels.box = tight_box(labels.label);
  return labels;
}

void UmdDataset::record_bad_frame(const std::string& message) const {
  std::lock_guard<std::mutex> lock(bad_mutex_);
  bad_frames_.push_back(message);
}

std::vector<std::string> UmdDataset::bad_frames() const {
  std::lock_guard<std::mutex> lock(bad_mutex_);
  return bad_frames_;
}

std::string UmdDataset::bad_frame_summary() const {
  std::lock_guard<std::mutex> lock(bad_mutex_);
  if (bad_frames_.empty()) return {};
  std::string summary = std::to_string(bad_frames_.size()) + " bad frame(s) skipped:";
  for (const auto& message : bad_frames_) summary += "\n  " + message;
  return summary;
}

}  // namespace affctx::datasets
