#include "model/predictor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "layers/boxes.h"
#include "model/zoom_pass.h"

namespace affctx::train {

int PredictedObject::affordance_pixels() const {
  int total = 0;
  for (int n : pixels) total += n;
  return total;
}

Predictor::Predictor(TrainedModel trained, PredictorOptions options) : trained_(std::move(trained)) {
  if (!trained_.model) throw std::invalid_argument("Predictor: no model");
  zoom_ = options.zoom ? *options.zoom : trained_.experiment.eval.zoom;
  if (!std::isfinite(zoom_) || zoom_ < 0) throw std::invalid_argument("Predictor: the zoom must be >= 0 (0 or 1: none)");
}

Predictor Predictor::from_run(const std::filesystem::path& run_dir, PredictorOptions options) {
  TrainedModel trained = load_trained_run(run_dir, options.overrides);
  return Predictor(std::move(trained), std::move(options));
}

Predictor Predictor::from_files(const std::filesystem::path& config, const std::filesystem::path& weights,
                                PredictorOptions options) {
  TrainedModel trained = load_trained_model(config, weights, options.overrides);
  return Predictor(std::move(trained), std::move(options));
}

void ModelSource::check(const std::string& command) const {
  if (run.empty() == (weights.empty() || config.empty()) || (!run.empty() && !(weights.empty() && config.empty())))
    throw std::invalid_argument(command + ": give either --run DIR, or both --weights W.h5 and --config C.yaml");
}

Predictor Predictor::from_source(const ModelSource& source, const std::string& command, PredictorOptions options) {
  source.check(command);
  return source.run.empty() ? from_files(source.config, source.weights, std::move(options))
                            : from_run(source.run, std::move(options));
}

void count_affordances(const cv::Mat& label, const std::vector<cv::Mat>& probability, PredictedObject& object) {
  object.pixels.fill(0);
  std::array<double, kNumAffordances> sums{};
  const cv::Rect window = box_pixels(object.box, label.cols, label.rows);
  for (int y = window.y; y < window.y + window.height; ++y) {
    const uint8_t* row = label.ptr<uint8_t>(y);
    for (int x = window.x; x < window.x + window.width; ++x) {
      const int id = row[x];
      if (id < 1 || id > kNumAffordances) continue;
      ++object.pixels[id - 1];
      if (static_cast<size_t>(id - 1) < probability.size()) sums[id - 1] += probability[id - 1].at<float>(y, x);
    }
  }
  for (int a = 0; a < kNumAffordances; ++a)
    object.mean_probability[a] = object.pixels[a] > 0 ? static_cast<float>(sums[a] / object.pixels[a]) : 0.f;
}

Prediction Predictor::predict(const cv::Mat& bgr, const cv::Mat& depth, const std::string& what) const {
  if (bgr.empty()) throw std::invalid_argument(what + ": the colour image is empty");
  if (bgr.type() != CV_8UC3) throw std::invalid_argument(what + ": the colour image must be 8-bit, 3 channels (BGR)");
  if (depth.empty()) throw std::invalid_argument(what + ": the depth image is empty (the network needs RGB-D)");
  if (depth.type() != CV_16UC1 && depth.type() != CV_32FC1)
    throw std::invalid_argument(what + ": the depth image must be 16-bit millimetres (PNG) or 32-bit float, one channel");
  if (depth.size() != bgr.size())
    throw std::invalid_argument(what + ": the depth image is " + std::to_string(depth.cols) + "x" +
                                std::to_string(depth.rows) + " but the colour image " + std::to_string(bgr.cols) +
                                "x" + std::to_string(bgr.rows) + " (they must be registered, of one size)");
  const auto t0 = std::chrono::steady_clock::now();
  const Experiment& ex = trained_.experiment;
  datasets::PreprocessOptions preprocess = ex.data.preprocess;
  if (bgr.cols != ex.data.expected_width || bgr.rows != ex.data.expected_height)
    preprocess.intrinsics = preprocess.intrinsics.resized(bgr.cols, bgr.rows);
  Prediction out;
  const cv::Mat input = datasets::make_rgbd_input(bgr, depth, preprocess, &out.support_plane_found, &out.support_planes);
  const datasets::NetworkInput network = datasets::network_input(input, preprocess);
  AffordanceMaps maps = trained_.model->infer(network.image.reshape({1, 3, network.size.height, network.size.width}),
                                              network.scale, bgr.rows, bgr.cols);
  const size_t first_pass = maps.detections.size();
  if (zoom_ > 1.f && !maps.detections.empty()) {
    cv::Rect window;
    maps = zoom_pass(*trained_.model, input, preprocess, std::move(maps), zoom_, &window);
    out.zoom_window = window;
  }

  // The second pass sees the zoomed object again: its detections replace the first pass's that they overlap.
  std::vector<bool> keep(maps.detections.size(), true);
  for (size_t i = 0; i < first_pass; ++i)
    for (size_t j = first_pass; j < maps.detections.size(); ++j)
      if (box_iou(maps.detections[i].box, maps.detections[j].box) > 0.5f) keep[i] = false;
  for (size_t i = 0; i < maps.detections.size(); ++i) {
    if (!keep[i]) continue;
    PredictedObject object;
    object.box = maps.detections[i].box;
    object.objectness = maps.detections[i].score;
    object.category = maps.detections[i].category;
    object.zoomed = i >= first_pass;
    count_affordances(maps.label, maps.probability, object);
    out.objects.push_back(object);
  }
  std::stable_sort(out.objects.begin(), out.objects.end(),
                   [](const PredictedObject& a, const PredictedObject& b) { return a.objectness > b.objectness; });
  out.label = std::move(maps.label);
  out.probability = std::move(maps.probability);
  out.ranked = std::move(maps.ranked);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace affctx::train
