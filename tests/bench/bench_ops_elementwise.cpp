// Speed of the elementwise, reduction and softmax ops on feature-map-sized tensors (float, as in training).
// Run: build/tests/bench_ops_elementwise [--benchmark_filter=Bias]. Numbers, with their machine, go in the
// report of the change that moves them.
#include <benchmark/benchmark.h>

#include "autograd/ops.h"

namespace affctx {
namespace {

Tensor random_map(const Shape& shape, uint64_t seed) {
  Rng rng(seed);
  Tensor t(shape);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = static_cast<float>(rng.uniform(-1, 1));
  return t;
}

// conv1_x-sized map of VGG-16 on a 224x224 input: 64 x 112 x 112 = 0.8 M floats.
const Shape kMap = {1, 64, 112, 112};

void set_bytes(benchmark::State& state, int64_t elements, int tensors) {
  state.SetBytesProcessed(state.iterations() * elements * tensors * static_cast<int64_t>(sizeof(float)));
}

void BM_AddSameShape(benchmark::State& state) {
  Variable a(random_map(kMap, 1)), b(random_map(kMap, 2));
  for (auto _ : state) benchmark::DoNotOptimize(add(a, b).value().data());
  set_bytes(state, shape_numel(kMap), 3);
}
BENCHMARK(BM_AddSameShape)->Unit(benchmark::kMicrosecond);

void BM_AddChannelBias(benchmark::State& state) {  // the [1, C, 1, 1] block path
  Variable a(random_map(kMap, 1)), b(random_map({1, 64, 1, 1}, 2));
  for (auto _ : state) benchmark::DoNotOptimize(add(a, b).value().data());
  set_bytes(state, shape_numel(kMap), 2);
}
BENCHMARK(BM_AddChannelBias)->Unit(benchmark::kMicrosecond);

void BM_MulSpatialMask(benchmark::State& state) {  // [N, 1, H, W] over [N, C, H, W]: the general strided path
  Variable a(random_map(kMap, 1)), b(random_map({1, 1, 112, 112}, 2));
  for (auto _ : state) benchmark::DoNotOptimize(mul(a, b).value().data());
  set_bytes(state, shape_numel(kMap), 2);
}
BENCHMARK(BM_MulSpatialMask)->Unit(benchmark::kMicrosecond);

void BM_ChannelBiasGradient(benchmark::State& state) {  // sum_to_shape [1, C, H, W] -> [1, C, 1, 1]
  const Tensor g = random_map(kMap, 3);
  for (auto _ : state) benchmark::DoNotOptimize(sum_to_shape(g, {1, 64, 1, 1}).data());
  set_bytes(state, shape_numel(kMap), 1);
}
BENCHMARK(BM_ChannelBiasGradient)->Unit(benchmark::kMicrosecond);

void BM_ReluForwardBackward(benchmark::State& state) {
  Variable x(random_map(kMap, 4), true);
  const Tensor seed = random_map(kMap, 5);
  for (auto _ : state) {
    relu(x).backward(seed);
    x.zero_grad();
  }
  set_bytes(state, shape_numel(kMap), 5);
}
BENCHMARK(BM_ReluForwardBackward)->Unit(benchmark::kMicrosecond);

void BM_SoftmaxOverChannels(benchmark::State& state) {  // per-pixel class scores of a 240 x 320 frame
  Variable x(random_map({1, 8, 240, 320}, 6));
  for (auto _ : state) benchmark::DoNotOptimize(softmax(x, 1).value().data());
  set_bytes(state, 8 * 240 * 320, 2);
}
BENCHMARK(BM_SoftmaxOverChannels)->Unit(benchmark::kMicrosecond);

void BM_CrossEntropyMapForwardBackward(benchmark::State& state) {
  Variable x(random_map({1, 8, 240, 320}, 7), true);
  std::vector<int> labels(240 * 320);
  for (size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<int>(i % 9) - 1;  // some ignored (-1)
  for (auto _ : state) {
    softmax_cross_entropy(x, labels).backward();
    x.zero_grad();
  }
  set_bytes(state, 8 * 240 * 320, 3);
}
BENCHMARK(BM_CrossEntropyMapForwardBackward)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace affctx

BENCHMARK_MAIN();
