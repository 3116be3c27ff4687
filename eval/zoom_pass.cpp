#include "eval/zoom_pass.h"

#include <algorithm>

namespace affctx::eval {

AffordanceMaps zoom_pass(const AffContext& model, const datasets::RawFrame& raw,
                         const datasets::PreprocessOptions& preprocess, AffordanceMaps first, float zoom,
                         cv::Rect* window_out) {
  if (window_out) *window_out = cv::Rect(0, 0, raw.bgr.cols, raw.bgr.rows);
  if (!(zoom > 1.f) || first.detections.empty()) return first;
  const auto top = std::max_element(first.detections.begin(), first.detections.end(),
                                    [](const Detection& a, const Detection& b) { return a.score < b.score; });
  const cv::Rect window = datasets::zoom_window(top->box, raw.bgr.cols, raw.bgr.rows, zoom);
  if (window_out) *window_out = window;

  // The whole frame is normalised (the support plane needs all of the depth), then the window is cut out.
  const cv::Mat input = datasets::make_rgbd_input(raw.bgr, raw.depth, preprocess);
  const float scale = datasets::resize_scale(window.width, window.height, preprocess);
  const cv::Size size = datasets::scaled_size(window.width, window.height, scale);
  const Tensor image = datasets::image_to_tensor(datasets::resize_image(input(window), size));
  AffordanceMaps second = model.infer(image.reshape({1, 3, size.height, size.width}), scale, window.height,
                                      window.width);

  // cv::Mat copies share pixels: write into fresh ones, so the caller's maps stay as they were.
  first.label = first.label.clone();
  second.label.copyTo(first.label(window));
  for (size_t a = 0; a < first.probability.size() && a < second.probability.size(); ++a) {
    first.probability[a] = first.probability[a].clone();
    second.probability[a].copyTo(first.probability[a](window));
  }
  for (Detection d : second.detections) {
    d.box = {d.box[0] + window.x, d.box[1] + window.y, d.box[2] + window.x, d.box[3] + window.y};
    first.detections.push_back(d);
  }
  return first;
}

}  // namespace affctx::eval
