// The default synthetic world of `affctx synth`: each tool in 3D (sim/tool_model.h) resting on a turntable in a
// UMD-like set-up (sim/scene.h), rendered as a Kinect sees it (sim/render.h), written as UMD frames plus the
// frame's metric ground truth as <stem>_scene.json (sim/scene_json.h).
#pragma once

#include <cstdint>
#include <string>

#include "datasets/frame_io.h"
#include "sim/scene.h"

namespace affctx::datasets {

// The tool of category/instance and its scene for a dataset seed, at width x height (the camera's intrinsics
// scaled from options.intrinsics' resolution).
sim::Scene synth_scene(const std::string& category, int instance, uint64_t seed, const sim::SceneOptions& options,
                       int width, int height);

// Frame `frame` (1-based, of `frames`) of a scene as UMD files in memory; `scene_json` (optional) receives the
// frame's ground truth.
RawFrame render_scene_frame(const sim::Scene& scene, int frame, int frames, uint64_t seed,
                            std::string* scene_json = nullptr);

// <tools>/<tool>/<tool>_<frame:08d>_scene.json beside a frame's four files.
std::string scene_json_path(const FramePaths& paths);

}  // namespace affctx::datasets
