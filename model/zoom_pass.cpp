#include "model/zoom_pass.h"

#include <algorithm>
#include <stdexcept>

namespace affctx::train {

AffordanceMaps zoom_pass(const AffContext& model, const cv::Mat& input, const datasets::PreprocessOptions& preprocess,
                         AffordanceMaps first, float zoom, cv::Rect* window_out) {
  if (input.type() != CV_32FC3) throw std::invalid_argument("zoom_pass: the input must be a CV_32FC3 preprocessed frame");
  if (window_out) *window_out = cv::Rect(0, 0, input.cols, input.rows);
  if (!(zoom > 1.f) || first.detections.empty()) return first;
  const auto top = std::max_element(first.detections.begin(), first.detections.end(),
                                    [](const Detection& a, const Detection& b) { return a.score < b.score; });
  const cv::Rect window = datasets::zoom_window(top->box, input.cols, input.rows, zoom);
  if (window_out) *window_out = window;

  if (window == cv::Rect(0, 0, input.cols, input.rows)) {
    // A box too large to zoom onto: the second pass would see the first pass's input at its scale and give its
    // maps and boxes again. Only the boxes are added, as the second pass's.
    const std::vector<Detection> again = first.detections;
    first.detections.insert(first.detections.end(), again.begin(), again.end());
    return first;
  }
  const datasets::NetworkInput network = datasets::network_input(input(window), preprocess);
  AffordanceMaps second = model.infer(network.image.reshape({1, 3, network.size.height, network.size.width}),
                                      network.scale, window.height, window.width);

  // cv::Mat copies share pixels: write into fresh ones, so the caller's maps stay as they were.
  first.label = first.label.clone();
  second.label.copyTo(first.label(window));
  for (size_t a = 0; a < first.probability.size() && a < second.probability.size(); ++a) {
    first.probability[a] = first.probability[a].clone();
    second.probability[a].copyTo(first.probability[a](window));
  }
  for (size_t a = 0; a < first.ranked.size() && a < second.ranked.size(); ++a) {
    first.ranked[a] = first.ranked[a].clone();
    second.ranked[a].copyTo(first.ranked[a](window));
  }
  for (Detection d : second.detections) {
    d.box = {d.box[0] + window.x, d.box[1] + window.y, d.box[2] + window.x, d.box[3] + window.y};
    first.detections.push_back(d);
  }
  return first;
}

}  // namespace affctx::train
