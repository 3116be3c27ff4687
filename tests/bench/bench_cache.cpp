// The HDF5 sample cache's size and read speed (datasets/cache.h) at a compression level:
//   build/bench_cache --config configs/affcontext_cpu.yaml --cache-dir DIR [--deflate 1] [--side train] [--set k=v]
// Fills DIR for the config's data (timed; an existing file in DIR is reused as it is), then reads every sample of
// the side (plain, and zoomed when the config zooms) twice, timing the second pass (the file in the page cache, as
// in a training's later epochs) and the first (what the disk gives), and prints the file's size.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "datasets/prefetch.h"
#include "datasets/umd_dataset.h"
#include "model/experiment.h"

using namespace affctx;

int main(int argc, char** argv) {
  std::string config = AFFCTX_SOURCE_DIR "/configs/affcontext_cpu.yaml", dir, side = "train";
  int deflate = 1;
  std::vector<std::string> overrides;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--config") config = v;
    else if (a == "--cache-dir") dir = v;
    else if (a == "--deflate") deflate = std::stoi(v);
    else if (a == "--side") side = v;
    else if (a == "--set") overrides.push_back(v);
    else {
      std::cerr << "bench_cache: unknown option " << a << "\n";
      return 2;
    }
  }
  if (dir.empty()) {
    std::cerr << "usage: bench_cache --cache-dir DIR [--config C.yaml] [--deflate 0-9] [--side train|test]\n";
    return 2;
  }
  overrides.push_back("data.cache_dir=" + dir);
  overrides.push_back("data.cache_deflate=" + std::to_string(deflate));
  const train::Experiment ex = train::load_experiment(config, overrides);
  datasets::DatasetOptions options = ex.data;
  options.side = datasets::parse_side(side);
  const datasets::UmdDataset data(options);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string path = data.open_cache();
  const double fill = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::vector<datasets::SampleRef> order = datasets::epoch_order(data, nullptr);
  std::vector<datasets::SampleRef> unflipped;
  for (const datasets::SampleRef& ref : order)
    if (!ref.flip) unflipped.push_back(ref);
  double pass[2] = {0, 0};
  for (double& seconds : pass) {
    const auto t = std::chrono::steady_clock::now();
    for (const datasets::SampleRef& ref : unflipped) (void)data.get(ref.index, false, ref.zoom);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  }
  const double bytes = static_cast<double>(std::filesystem::file_size(path));
  std::cout << "cache " << path << " (deflate " << deflate << "): " << bytes / 1e6 << " MB for " << unflipped.size()
            << " samples of the " << side << " side (" << bytes / unflipped.size() / 1e3 << " kB each)\n"
            << "open/fill " << fill << " s; read all: first pass " << pass[0] << " s (" << 1e3 * pass[0] / unflipped.size()
            << " ms/sample), second " << pass[1] << " s (" << 1e3 * pass[1] / unflipped.size() << " ms/sample)\n";
  return 0;
}
