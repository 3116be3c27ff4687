// The synthetic UMD dataset, written in exactly the real dataset's layout (tools/<tool>_<NN>/..., split files,
// tool_categories.txt), so the loader cannot tell it from the real one. Each tool turns on a turntable over its
// frames. Two styles:
//   3d (default)  tools in 3D on a turntable in a UMD-like room, seen obliquely by a ray-cast Kinect, metric depth,
//                 randomised appearance, and a <stem>_scene.json of ground truth per frame (synth/synth_3d.h);
//   flat          the first generator: flat parts drawn from straight above on a table filling the frame (kept
//                 to measure how a model trained on one world does on the other).
// Deterministic: every frame is rendered from its own seed, so the bytes do not depend on the thread count.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include "datasets/frame_io.h"
#include "synth/synth_parts.h"
#include "sim/scene.h"

namespace affctx::datasets {

enum class SynthStyle { k3d, kFlat };
SynthStyle parse_synth_style(const std::string& text);  // "3d" | "flat"; throws std::invalid_argument
const char* synth_style_name(SynthStyle style);

struct SynthOptions {
  std::string out;  // the dataset root to write (tools/ and the text files go directly under it)
  int tools_per_category = 3;
  int frames_per_tool = 20;
  uint64_t seed = 1;
  int width = kUmdWidth, height = kUmdHeight;
  MatVersion mat_version = MatVersion::kV5;
  bool force = false;          // replace an existing tools/ folder under `out` (otherwise that is an error)
  bool contact_sheet = true;   // write <out>/contact_sheet.png
  SynthStyle style = SynthStyle::k3d;
  sim::SceneOptions scene;     // the 3D style's randomisation (sim/scene.h has the defaults)
  bool scene_json = true;      // the 3D style: write <stem>_scene.json beside each frame
  std::ostream* log = nullptr;  // progress over the frames (core/progress.h); nullptr: quiet
};

struct SynthReport {
  int tools = 0, frames = 0;
  double seconds = 0;
  std::string contact_sheet;  // path, empty when not written
};

// Writes the whole dataset; throws std::runtime_error naming the file on an I/O error, or when `out` already
// holds tools/ and force is not set.
SynthReport synthesize_dataset(const SynthOptions& options);

// Frame `frame` (1-based) of tool `instance` of `category`, exactly as synthesize_dataset writes it for `options`
// (either style; `scene_json`, optional, receives the 3D style's ground truth).
RawFrame synth_frame(const SynthOptions& options, const std::string& category, int instance, int frame,
                     std::string* scene_json = nullptr);

// The flat style: the tool of category/instance for a dataset seed (what synthesize_dataset renders).
Tool synth_tool(const std::string& category, int instance, uint64_t seed);
// Frame `frame` (1-based, of frames_per_tool) of that tool at width x height.
RawFrame render_frame(const Tool& tool, const std::string& tool_name, int frame, int frames_per_tool, uint64_t seed,
                      int width, int height);

}  // namespace affctx::datasets
