// Greedy non-maximum suppression (py-faster-rcnn's cpu_nms), with the +1 box convention of layers/boxes.h.
#pragma once

#include <vector>

#include "layers/boxes.h"

namespace affctx {

// Visits boxes by descending score (ties: lower index first) and keeps a box unless its IoU with an already kept
// box is > iou_threshold. Returns the kept indices into `boxes`, highest score first; at most max_keep of them
// (max_keep < 0: no limit). scores.size() must equal boxes.size(); NaN scores sort last.
std::vector<int> nms(const std::vector<Box>& boxes, const std::vector<float>& scores, float iou_threshold,
                     int max_keep = -1);

// Indices of the top_n highest scores, highest first (ties: lower index first; top_n < 0 or > size: all).
std::vector<int> top_n_by_score(const std::vector<float>& scores, int top_n);

}  // namespace affctx
