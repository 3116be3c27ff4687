// A label map drawn over its image in the paper's colours (datasets/umd_format.h: affordance_colours_rgb), half
// transparent so the object stays visible under its labels: evaluation overlays, contact sheets, `affctx infer`
// and `affctx act` pictures all draw with it.
#pragma once

#include <opencv2/core.hpp>

namespace affctx::datasets {

// bgr: CV_8UC3 of the label map's size, or empty (a grey image); label: CV_8UC1, ids 0..7 (0 and ids above 7 are
// not drawn) -> CV_8UC3. Throws std::invalid_argument on another type or size.
cv::Mat render_label_overlay(const cv::Mat& bgr, const cv::Mat& label);

}  // namespace affctx::datasets
