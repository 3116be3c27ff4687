#include "eval/evaluate.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <ostream>
#include <stdexcept>
#include <thread>

#include "datasets/preprocess.h"
#include "datasets/provenance.h"
#include "datasets/umd_dataset.h"
#include "eval/detection_accuracy.h"
#include "eval/gallery.h"
#include "eval/report.h"
#include "core/progress.h"

namespace affctx::eval {
namespace {

struct PredictedFrame {
  datasets::RawFrame raw;
  train::Prediction prediction;
};

// Frames 0..count-1 made by `workers` threads (each with one OpenMP thread), handed out in order by take(), at
// most 2 x workers ahead of the consumer. An error of a worker is rethrown by take() at its frame.
class FramePipeline {
 public:
  FramePipeline(size_t count, size_t workers, std::function<PredictedFrame(size_t)> make)
      : count_(count), window_(2 * std::max<size_t>(1, std::min(workers, count))), make_(std::move(make)) {
    for (size_t w = 0; w < window_ / 2; ++w) threads_.emplace_back([this] { run(); });
  }
  ~FramePipeline() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  size_t workers() const { return threads_.size(); }

  PredictedFrame take(size_t i) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return ready_.count(i) || errors_.count(i); });
    taken_ = i + 1;
    changed_.notify_all();
    if (errors_.count(i)) std::rethrow_exception(errors_.at(i));
    PredictedFrame frame = std::move(ready_.at(i));
    ready_.erase(i);
    return frame;
  }

 private:
  void run() {
    omp_set_num_threads(1);
    while (true) {
      size_t i;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return stop_ || next_ >= count_ || next_ < taken_ + window_; });
        if (stop_ || next_ >= count_) return;
        i = next_++;
      }
      std::exception_ptr error;
      PredictedFrame frame;
      try {
        frame = make_(i);
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mutex_);
      if (error)
        errors_[i] = error;
      else
        ready_[i] = std::move(frame);
      changed_.notify_all();
    }
  }

  const size_t count_, window_;  // frames in all, and the most made ahead of take()
  std::function<PredictedFrame(size_t)> make_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<size_t, PredictedFrame> ready_;
  std::map<size_t, std::exception_ptr> errors_;
  size_t next_ = 0, taken_ = 0;
  bool stop_ = false;
  std::vector<std::thread> threads_;  // last: started when everything above exists
};

// The dataset as evaluation reads it: the side asked for (or the config's), whole frames, unflipped, uncached.
datasets::DatasetOptions evaluation_data_options(const train::Experiment& ex, const EvaluationOptions& options) {
  datasets::DatasetOptions data_options = ex.data;
  data_options.flip = false;
  data_options.object_zoom = 0;  // frames are scored whole (a zoomed second pass is the Predictor's)
  data_options.cache_dir.clear();  // the Predictor preprocesses each frame as it would a camera's
  data_options.side = datasets::parse_side(options.side.empty() ? ex.eval.side : options.side);
  return data_options;
}

// What the report says about the run: the method and its switches, the weights, and the data scored.
RunInfo run_info(const train::Predictor& predictor, const datasets::UmdDataset& data,
                 const datasets::DatasetOptions& data_options) {
  const train::Experiment& ex = predictor.experiment();
  RunInfo info;
  info.method = ex.model.variant_name();
  info.variant = {{"attention", ex.model.attention}, {"attribute", ex.model.attribute},
                  {"mask_loss", ex.model.mask_loss}, {"multi", ex.model.multi},
                  {"config", ex.config_path.string()}, {"weights", predictor.weights().string()}};
  // Only class-aware runs say their detector, so objectness runs' variants read as they always have.
  if (ex.model.class_aware()) info.variant["detector"] = ex.model.detector;
  info.data_kind = datasets::data_kind_of(data.root());
  info.split = data_options.split.name;
  info.side = datasets::side_name(data_options.side);
  return info;
}

// Frame i of the side read from its files and predicted.
PredictedFrame predict_frame(const train::Predictor& predictor, const datasets::UmdDataset& data,
                             const datasets::DatasetOptions& data_options, size_t i) {
  const datasets::FrameRecord& record = data.frame(i);
  const datasets::FramePaths paths = datasets::frame_paths(data.root(), record.tool, record.frame);
  PredictedFrame out;
  out.raw = datasets::read_raw_frame(paths, data_options.expected_width, data_options.expected_height);
  out.prediction = predictor.predict(out.raw.bgr, out.raw.depth, paths.rgb);
  return out;
}

// The gallery of the scored frames. The picks need every frame's score, so their frames (at most 3 x 7) are
// predicted again once scoring is done, rather than every frame's images being kept until then.
// Returns the number of frames in it.
size_t write_gallery_of(const std::vector<ImageScores>& scores, const std::filesystem::path& eval_dir,
                        const train::Predictor& predictor, const datasets::UmdDataset& data,
                        const datasets::DatasetOptions& data_options, size_t workers) {
  const std::vector<GalleryPick> picks = pick_gallery(scores);
  const std::vector<size_t> frames = gallery_frames(picks);
  std::map<size_t, cv::Mat> strips;
  FramePipeline pipeline(frames.size(), workers,
                         [&](size_t k) { return predict_frame(predictor, data, data_options, frames[k]); });
  for (size_t k = 0; k < frames.size(); ++k) {
    const PredictedFrame frame = pipeline.take(k);
    strips[frames[k]] = render_strip(frame.raw.bgr, frame.prediction.label, frame.raw.label);
  }
  write_gallery(eval_dir, picks, scores, strips);
  return frames.size();
}

// A predicted frame as the report scores it; for a ranked run its rank maps and predicted maps are moved out.
EvalImage scored_image(const datasets::FrameRecord& record, PredictedFrame& frame, bool ranked) {
  datasets::RawFrame& raw = frame.raw;
  train::Prediction& prediction = frame.prediction;
  EvalImage scored;
  scored.id = record.id;
  scored.pred_label = prediction.label;
  scored.gt_label = raw.label;
  if (ranked) {
    // Multi's ranked maps combine its rank branches; the others' probability maps are their ranked output.
    scored.prob = std::move(prediction.ranked.empty() ? prediction.probability : prediction.ranked);
    scored.gt_rank = std::move(raw.ranks);
  }
  return scored;
}

// The summary at the end of the log: each affordance's weighted F-measure and their average, a class-aware
// run's detection accuracy, the inference speed.
void log_summary(std::ostream& log, const nlohmann::json& scores, const RunInfo& info, size_t count,
                 const DetectionAccuracy* detection_accuracy, double inference_seconds,
                 const std::filesystem::path& eval_dir) {
  log << "\nweighted F-measure (" << info.side << ", " << count << " images):\n";
  for (const auto& key : affordance_keys()) {
    const auto& v = scores["fmeasure"][std::string(key)];
    log << "  " << key << ": " << (v.is_null() ? std::string("-") : std::to_string(v.get<double>())) << "\n";
  }
  const auto& avg = scores["fmeasure"]["average"];
  log << "  average: " << (avg.is_null() ? std::string("-") : std::to_string(avg.get<double>())) << "\n";
  if (detection_accuracy)
    log << "\ndetection accuracy (" << info.side << ", IoU >= " << detection_accuracy->iou_threshold()
        << "; accuracy: the best-scoring overlapping detection has the object's class; top-1 frame: the frame's "
        << "top detection has it):\n"
        << detection_accuracy->table();
  log << "inference " << count / std::max(1e-9, inference_seconds) << " images/s; results in " << eval_dir.string()
      << "\n";
}

}  // namespace

nlohmann::json evaluate(const train::Predictor& predictor, const EvaluationOptions& options) {
  if (options.out_dir.empty()) throw std::invalid_argument("evaluate: no output folder");
  const train::Experiment& ex = predictor.experiment();
  const datasets::DatasetOptions data_options = evaluation_data_options(ex, options);
  const datasets::UmdDataset data(data_options);
  const int limit = options.limit >= 0 ? options.limit : ex.eval.limit;
  const size_t count = limit > 0 ? std::min<size_t>(data.size(), static_cast<size_t>(limit)) : data.size();
  if (count == 0)
    throw std::runtime_error("eval: the " + datasets::side_name(data_options.side) +
                             " side of the split has no frames (" + data.root() + ")");

  const RunInfo info = run_info(predictor, data, data_options);
  const bool class_aware = ex.model.class_aware();
  ReportOptions report_options;
  report_options.legacy_umd_averaging = options.legacy_umd_averaging;
  const int overlays = options.overlays >= 0 ? options.overlays : ex.eval.overlays;
  report_options.overlay_limit = overlays;
  report_options.overlay_every = overlays > 0 ? std::max<int>(1, static_cast<int>(count) / overlays) : 0;
  EvalReport report(options.out_dir, info, report_options);

  std::ostream* log = options.log;
  if (log)
    *log << "affctx eval: " << info.method << " (" << predictor.weights().string() << ") on " << count << " "
         << info.side << " frames of " << data.root() << " [" << info.data_kind << ", split " << info.split << "]\n";
  std::unique_ptr<Progress> progress;
  if (log) {
    ProgressOptions progress_options;
    progress_options.total_iterations = static_cast<int64_t>(count);
    progress_options.log_every = 50;
    progress = std::make_unique<Progress>(*log, progress_options);
  }
  const bool ranked = ex.model.ranked();
  DetectionAccuracy detection_accuracy;
  double inference_seconds = 0;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const size_t workers = options.workers > 0 ? static_cast<size_t>(options.workers) : cores;
  FramePipeline pipeline(count, workers,
                         [&](size_t i) { return predict_frame(predictor, data, data_options, i); });
  if (log && pipeline.workers() > 1) *log << "predicting " << pipeline.workers() << " frames at once\n";
  for (size_t i = 0; i < count; ++i) {
    const datasets::FrameRecord& record = data.frame(i);
    PredictedFrame frame = pipeline.take(i);
    inference_seconds += frame.prediction.seconds;
    if (class_aware) {
      // The frame's object: the tight box of its labelled pixels, as corners inclusive like the detections'.
      const Box extent = datasets::tight_box(frame.raw.label);
      if (extent[2] > extent[0] && extent[3] > extent[1])
        detection_accuracy.add_frame({extent[0], extent[1], extent[2] - 1.0f, extent[3] - 1.0f},
                                     record.category_index, frame.prediction.objects);
    }
    const bool overlay = report_options.overlay_every > 0 && i % report_options.overlay_every == 0;
    report.add_image(scored_image(record, frame, ranked), overlay ? frame.raw.bgr : cv::Mat());
    if (progress) progress->update(static_cast<int64_t>(i + 1), {}, std::nan(""), frame.prediction.seconds);
  }
  if (progress) progress->finish();
  nlohmann::json extra = {{"timing", {{"inference_seconds", inference_seconds},
                                      {"inference_images_per_second", count / std::max(1e-9, inference_seconds)}}},
                          // `affctx tables --aggregate-seeds` groups runs by the fingerprint and reports the seeds
                          {"training", {{"seed", ex.seed}, {"config_fingerprint", train::config_fingerprint(ex)}}}};
  if (class_aware) {
    extra["detection_accuracy"] = detection_accuracy.to_json();
    detection_accuracy.write_csv(report.eval_dir());
  }
  const nlohmann::json scores = report.finish(extra);
  const std::filesystem::path gallery_json = report.eval_dir() / "gallery.json";
  if (options.gallery && ex.eval.gallery) {
    const size_t frames = write_gallery_of(report.image_scores(), report.eval_dir(), predictor, data, data_options,
                                           workers);
    if (log) *log << "gallery: " << gallery_json.string() << " (" << frames << " frames)\n";
  } else if (remove_gallery(report.eval_dir()) && log) {
    *log << "gallery: off; removed the earlier " << gallery_json.string() << "\n";
  }
  if (log)
    log_summary(*log, scores, info, count, class_aware ? &detection_accuracy : nullptr, inference_seconds,
                report.eval_dir());
  return scores;
}

}  // namespace affctx::eval
