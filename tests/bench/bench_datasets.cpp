// Data pipeline speed: rendering a synthetic frame, decoding + preprocessing a 640x480 frame to the CPU training
// size, and the same through the HDF5 cache. Run: build/tests/bench_datasets
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "synth/synth.h"
#include "datasets/umd_dataset.h"

namespace {

using namespace affctx::datasets;

// A small 640x480 dataset in the temp dir, made once per process.
const std::string& bench_dataset() {
  static const std::string root = [] {
    const std::string dir = (std::filesystem::temp_directory_path() / "affctx_bench_datasets").string();
    SynthOptions options;
    options.out = dir;
    options.tools_per_category = 1;
    options.frames_per_tool = 2;
    options.force = true;
    options.contact_sheet = false;
    synthesize_dataset(options);
    return dir;
  }();
  return root;
}

void BM_RenderFrame640x480(benchmark::State& state) {
  const Tool tool = synth_tool("mug", 1, 1);
  int frame = 1;
  for (auto _ : state) benchmark::DoNotOptimize(render_frame(tool, "mug_01", frame++ % 20 + 1, 20, 1, 640, 480));
}
BENCHMARK(BM_RenderFrame640x480)->Unit(benchmark::kMillisecond);

void BM_LoadSample(benchmark::State& state, bool cached) {
  DatasetOptions options;
  options.root = bench_dataset();
  options.preprocess.shorter_side = static_cast<int>(state.range(0));
  const std::string cache = (std::filesystem::temp_directory_path() / "affctx_bench_cache").string();
  if (cached) {
    std::filesystem::remove_all(cache);
    options.cache_dir = cache;
  }
  const UmdDataset dataset(options);
  if (cached) {
    for (size_t i = 0; i < dataset.size(); ++i) dataset.get(i);  // fill the cache
  }
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(dataset.get(i++ % dataset.size()));
}
BENCHMARK_CAPTURE(BM_LoadSample, decode, false)->Arg(120)->Arg(600)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadSample, cached, true)->Arg(120)->Arg(600)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
