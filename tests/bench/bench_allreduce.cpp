// The gradient allreduce of data-parallel training (train/distributed.h), measured and projected.
//
//   mpirun -np 2 build/bench_allreduce [--repeats 10] [--config C.yaml --seconds S --epoch-images M ...]
//
// For each config (default: the paper's configs/affcontext.yaml and the real-UMD CPU config
// configs/affcontext_umd_cpu.yaml), builds the network, counts the parameters that train (lr_mult > 0: what
// the allreduce moves) and times GradientAverager::sum over the ranks, 25 MB buckets as in training (the median of
// --repeats). Then a projection, labelled as one: a ring allreduce over N nodes moves 2(N-1)/N of the bytes over
// each node's link, so at B bytes/s it takes 2(N-1)/N x bytes / B plus 2(N-1) latencies per bucket (50 us
// assumed); an iteration is the measured compute time of one image (--seconds, per config) plus the allreduce
// (no overlap assumed), and an epoch of M images takes M / N iterations.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "layers/affcontext.h"
#include "train/distributed.h"
#include "model/experiment.h"
#include "train/sgd.h"

using namespace affctx;

namespace {

struct Case {
  std::string config;
  double compute_seconds;  // one image's forward + backward + step on one node, measured before (docs/benchmarks/network.md)
  double epoch_images;     // images per epoch of the real UMD category split's training side
  std::string compute_note;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  train::DistributedSession session;
  const train::Communicator& comm = train::Communicator::world();
  int repeats = 10;
  std::vector<Case> cases;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeats" && i + 1 < argc) {
      repeats = std::stoi(argv[++i]);
    } else if (a == "--config" && i + 3 < argc && std::string(argv[i + 2]) == "--seconds") {
      Case c{argv[i + 1], std::stod(argv[i + 3]), 0, "given"};
      i += 3;
      if (i + 2 < argc && std::string(argv[i + 1]) == "--epoch-images") {
        c.epoch_images = std::stod(argv[i + 2]);
        i += 2;
      }
      cases.push_back(c);
    } else {
      std::cerr << "usage: mpirun -np N bench_allreduce [--repeats R] [--config C.yaml --seconds S "
                   "[--epoch-images M]]...\n";
      return 2;
    }
  }
  if (cases.empty()) {
    // docs/benchmarks/network.md: the paper config's iteration (VGG-16, 800x600, mask 244) took 258 s on this 2-core machine; the
    // real-UMD CPU config's 1.3 s with one thread. The category split's training side: 20,874 frames, x2 flips
    // (the paper), x2 again with the CPU config's zoom.
    cases.push_back({AFFCTX_SOURCE_DIR "/configs/affcontext.yaml", 258, 20874 * 2, "docs/benchmarks/network.md, 2 threads"});
    cases.push_back({AFFCTX_SOURCE_DIR "/configs/affcontext_umd_cpu.yaml", 1.3, 20874 * 4, "docs/benchmarks/network.md, 1 thread"});
  }
  if (comm.is_root())
    std::cout << "bench_allreduce: " << comm.size() << " rank(s), " << repeats << " repeats, median\n\n";
  for (const Case& c : cases) {
    const train::Experiment ex = train::load_experiment(c.config, {"model.pretrained="});
    Rng rng(1);
    AffContext model(ex.model, rng);
    std::vector<NamedParameter> params = model.named_parameters();
    const std::vector<train::ParamGroupRule> rules = train::parameter_rules(ex.solver, params);
    std::vector<NamedParameter> trainable;
    size_t elements = 0;
    for (size_t k = 0; k < params.size(); ++k) {
      if (rules[k].lr_mult == 0) continue;
      Variable& v = params[k].second;
      Tensor g(v.value().shape());
      for (int64_t i = 0; i < g.numel(); ++i) g.data()[i] = 1e-3f * static_cast<float>(i % 97);
      v.mutable_grad() = g;
      trainable.push_back(params[k]);
      elements += static_cast<size_t>(g.numel());
    }
    train::GradientAverager averager(trainable);
    const std::vector<int64_t> all(trainable.size(), 1);
    std::vector<double> seconds;
    for (int r = 0; r < repeats + 1; ++r) {
      comm.barrier();
      averager.sum(comm, all);
      if (r > 0) seconds.push_back(averager.seconds_last());  // the first warms the buffers and the transport
    }
    double t = median(seconds);
    comm.allreduce_sum(&t, 1);
    t /= comm.size();
    if (!comm.is_root()) continue;
    const double bytes = static_cast<double>(elements) * sizeof(float);
    std::printf("## %s\n\ntrainable parameters: %zu (%.1f MB of float32 gradients), %zu bucket(s) of <= 25 MB\n",
                ex.name.c_str(), elements, bytes / 1e6, averager.buckets());
    std::printf("measured allreduce over %d rank(s) on this machine (shared memory): %.4f s (%.2f GB/s of gradient)\n\n",
                comm.size(), t, bytes / std::max(1e-12, t) / 1e9);
    std::printf("PROJECTION (not measured): one image per node per iteration, compute %.3g s per iteration (%s), "
                "ring allreduce, no overlap, 50 us latency per message; epoch of %.0f images\n\n",
                c.compute_seconds, c.compute_note.c_str(), c.epoch_images);
    std::printf("| nodes | allreduce 10 Gb/s | allreduce 25 Gb/s | iteration 10 Gb/s | iteration 25 Gb/s | "
                "epoch 10 Gb/s | epoch 25 Gb/s |\n|---:|---:|---:|---:|---:|---:|---:|\n");
    for (int n : {1, 2, 4, 8, 16, 32, 64}) {
      double comm_s[2], iter_s[2], epoch_h[2];
      const double gbps[2] = {10, 25};
      for (int b = 0; b < 2; ++b) {
        comm_s[b] = n == 1 ? 0
                           : 2.0 * (n - 1) / n * bytes / (gbps[b] * 1e9 / 8) +
                                 2.0 * (n - 1) * averager.buckets() * 50e-6;
        iter_s[b] = c.compute_seconds + comm_s[b];
        epoch_h[b] = c.epoch_images / n * iter_s[b] / 3600;
      }
      std::printf("| %d | %.3f s | %.3f s | %.3f s | %.3f s | %.1f h | %.1f h |\n", n, comm_s[0], comm_s[1],
                  iter_s[0], iter_s[1], epoch_h[0], epoch_h[1]);
    }
    std::printf("\n");
  }
  return 0;
}
