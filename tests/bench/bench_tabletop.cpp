// Speed of a table-top scene (sim/tabletop.h) on one thread: building four objects' models (geometry, mass
// properties, resting pose), placing them, and ray casting the 640x480 frame with Kinect noise, per scene; each
// iteration a new seed. The target is about half a second per scene on one core.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "sim/tabletop.h"

namespace affctx::sim {
namespace {

TabletopSpec four_objects(bool props) {
  TabletopSpec spec;
  for (const char* name : {"knife", "mug", "spoon", "hammer"}) spec.objects.push_back({name, std::nullopt});
  if (props)
    for (const char* kind : {"peg", "string", "beans"}) spec.props.push_back({kind, std::nullopt});
  return spec;
}

void run(benchmark::State& state, const TabletopSpec& spec, bool render) {
  cv::setNumThreads(1);  // the blur and noise fills in OpenCV: one core, like the ray caster
  uint64_t seed = 1;
  for (auto _ : state) {
    const TabletopScene scene = make_tabletop(spec, seed++);
    if (render) {
      const TabletopFrame frame = render_tabletop(scene);
      benchmark::DoNotOptimize(frame.bgr.data);
    } else {
      benchmark::DoNotOptimize(scene.objects.data());
    }
  }
}

void BM_TabletopMakeAndRender4Objects(benchmark::State& state) { run(state, four_objects(false), true); }
BENCHMARK(BM_TabletopMakeAndRender4Objects)->Unit(benchmark::kMillisecond)->Iterations(8);

void BM_TabletopMakeAndRender4ObjectsAnd3Props(benchmark::State& state) { run(state, four_objects(true), true); }
BENCHMARK(BM_TabletopMakeAndRender4ObjectsAnd3Props)->Unit(benchmark::kMillisecond)->Iterations(8);

// The share of make_tabletop alone (the models' mass grids and resting searches).
void BM_TabletopMake4Objects(benchmark::State& state) { run(state, four_objects(false), false); }
BENCHMARK(BM_TabletopMake4Objects)->Unit(benchmark::kMillisecond)->Iterations(8);

}  // namespace
}  // namespace affctx::sim

BENCHMARK_MAIN();
