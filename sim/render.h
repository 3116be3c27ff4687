// Renders one frame of a Scene, or any view of solids and tools, as a Kinect would see it: colour by ray
// casting (the set-up's solids analytically, the tools by sphere tracing their parts' distance functions),
// Lambert and Blinn-Phong shading under a lamp with shadows (soft for the tools) and ambient light, then blur and
// sensor noise; depth as the camera z in millimetres with Kinect-like noise (disparity quantisation growing with
// z^2, correlated noise, holes in the projector's shadow, at depth edges, on dark, shiny and grazing surfaces,
// and a dead strip at the left border); labels and ranks of the tool part hit at each pixel, and which tool and
// part it is.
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
  cv::Mat part;                // CV_16S, index of the tool part hit (in its tool), -1 elsewhere
  cv::Mat tool;                // CV_16S, index into RenderView::tools of the tool hit, -1 elsewhere
};

// A solid of the set-up, or a tool, at its pose in the view (the pointers must outlive the render).
struct PlacedSolid {
  const Solid* solid = nullptr;
  Pose world_from_solid = Pose::Identity();
};
struct PlacedTool {
  const ToolModel* tool = nullptr;
  Pose world_from_tool = Pose::Identity();
};

// All one rendered view depends on: the camera, every solid and tool at its pose, the lights and the sensor.
// A Scene's frame is one such view with one tool (scene_view); a table-top scene is one with many.
struct RenderView {
  CameraIntrinsics intrinsics;
  Pose world_from_camera = Pose::Identity();
  std::vector<PlacedSolid> solids;
  std::vector<PlacedTool> tools;
  Capture capture;
  // Soft shadows from the parts' exact distances wherever they could darken. false: a part's bounding sphere
  // stands in for it beyond 1 cm, which casts a faint false ring around long parts' shadows; the dataset
  // generator's frames have always been rendered so, and scene_view keeps them so, byte for byte.
  bool exact_penumbra = false;
};

// The view of a Scene's frame: its solids (the turntable turned to `state`) and its tool.
RenderView scene_view(const Scene& scene, const FrameState& state);

// Renders a view. Where tools overlap in the image the nearest surface wins; shadows fall from every tool.
RenderedFrame render_view(const RenderView& view, uint64_t seed);

// render_view(scene_view(scene, state), seed).
RenderedFrame render_frame(const Scene& scene, const FrameState& state, uint64_t seed);

// The tool's pose in camera coordinates at `state`.
Pose camera_from_tool(const Scene& scene, const FrameState& state);

}  // namespace affctx::sim
