#include "synth/synth_3d.h"

#include "synth/synth_seed.h"
#include "datasets/umd_format.h"
#include "sim/render.h"
#include "sim/scene_json.h"

namespace affctx::datasets {

static_assert(affctx::kGrasp == kGrasp && affctx::kCut == kCut && affctx::kScoop == kScoop &&
                  affctx::kContain == kContain && affctx::kPound == kPound &&
                  affctx::kSupport == kSupport && affctx::kWrapGrasp == kWrapGrasp,
              "sim/ and datasets/ must agree on the UMD label ids");

sim::Scene synth_scene(const std::string& category, int instance, uint64_t seed, const sim::SceneOptions& options,
                       int width, int height) {
  const std::string name = ToolName{category, instance}.str();
  Rng tool_rng(mix_seed(seed ^ 0x3D7001ull, category, static_cast<uint64_t>(instance)));
  const sim::ToolModel tool = sim::build_tool_model(category, tool_rng);
  sim::SceneOptions scaled = options;
  scaled.intrinsics = options.intrinsics.resized(width, height);
  Rng scene_rng(mix_seed(seed ^ 0x5CE7E3Dull, name, 0));
  return sim::make_scene(tool, name, scaled, scene_rng);
}

RawFrame render_scene_frame(const sim::Scene& scene, int frame, int frames, uint64_t seed, std::string* scene_json) {
  const sim::FrameState state = sim::frame_state(scene, frame, frames);
  sim::RenderedFrame rendered =
      sim::render_frame(scene, state, mix_seed(seed ^ 0xF3A3Eull, scene.tool_name, static_cast<uint64_t>(frame)));
  if (scene_json) *scene_json = sim::frame_json(scene, state, frames).dump(1);
  RawFrame raw;
  raw.bgr = rendered.bgr;
  raw.depth = rendered.depth;
  raw.label = rendered.label;
  raw.ranks = std::move(rendered.ranks);
  return raw;
}

std::string scene_json_path(const FramePaths& paths) { return beside_rgb(paths.rgb, "_scene.json"); }

}  // namespace affctx::datasets
