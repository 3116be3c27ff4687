// Renders one frame of a Scene as a Kinect would see it: colour by ray casting (the set-up's solids
// analytically, the tool by sphere tracing its parts' distance functions), Lambert and Blinn-Phong shading
// under a lamp with shadows (soft for the tool) and ambient light, then blur and sensor noise; depth as the
// camera z in millimetres with Kinect-like noise (disparity quantisation growing with z^2, correlated noise,
// holes in the projector's shadow, at depth edges, on dark, shiny and grazing surfaces, and a dead strip at the
// left border); labels and ranks of the tool part hit at each pixel.
//
// Deterministic: the same scene, state and seed give the same bytes. One thread per call.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/scene.h"

namespace affctx::sim {

struct RenderedFrame {
  cv::Mat bgr;                 // CV_8UC3
  cv::Mat depth;               // CV_16U, camera z in mm, 0 = missing
  cv::Mat label;               // CV_8U, 0..7
  std::vector<cv::Mat> ranks;  // 7 x CV_8U
  cv::Mat part;                // CV_16S, index of the tool part hit, -1 elsewhere
};

RenderedFrame render_frame(const Scene& scene, const FrameState& state, uint64_t seed);

// The tool's pose in camera coordinates at `state`.
Pose camera_from_tool(const Scene& scene, const FrameState& state);

}  // namespace affctx::sim
