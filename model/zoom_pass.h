// A zoomed second pass for small objects: after the first pass over the whole frame, the window zoom_window()
// that zooms `zoom` times onto the top-scoring detection is cut from the full-resolution preprocessed frame,
// run through the network at the input size, and its maps replace the first pass's inside the window. Trained
// for by data.object_zoom (the same windows, around the ground-truth box). UMD frames show one object each; the
// pass refines the most confident detection only.
#pragma once

#include <opencv2/core.hpp>

#include "datasets/preprocess.h"
#include "layers/affcontext.h"

namespace affctx::train {

// input: the whole frame preprocessed at full resolution (datasets::make_rgbd_input: CV_32FC3, the depth
// normalised over the whole frame, as the support plane needs all of it). `first`: the model's maps of the whole
// frame at that resolution. Returns `first` unchanged when zoom <= 1 or there is no detection; else the maps with
// the window's replaced, the window's detections added (in frame pixels), and `window` (optional) set to the
// window used (the whole frame when there was no second pass).
AffordanceMaps zoom_pass(const AffContext& model, const cv::Mat& input, const datasets::PreprocessOptions& preprocess,
                         AffordanceMaps first, float zoom, cv::Rect* window = nullptr);

}  // namespace affctx::train
