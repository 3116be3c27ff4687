// The proposal layer at the paper's sizes: a 38 x 50 map with 15 anchors (28,500 boxes), training (12000/2000)
// and testing (6000/1000) top-N, random scores and small random deltas.
#include <benchmark/benchmark.h>

#include "core/random.h"
#include "layers/anchors.h"
#include "layers/proposals.h"

namespace affctx {
namespace {

void BM_Proposals(benchmark::State& state) {
  const int fh = 38, fw = 50;
  const std::vector<Box> anchors = shift_anchors(generate_anchors(), fh, fw, 16);
  const int64_t n = static_cast<int64_t>(anchors.size());
  Rng rng(1);
  Tensor probs({n}), deltas({n, 4});
  for (int64_t i = 0; i < n; ++i) probs[i] = static_cast<float>(rng.uniform());
  for (int64_t i = 0; i < 4 * n; ++i) deltas[i] = static_cast<float>(rng.normal(0.0, 0.1));
  const ProposalOptions opt = state.range(0) ? ProposalOptions::training() : ProposalOptions::testing();
  size_t kept = 0;
  for (auto _ : state) kept = generate_proposals(probs, deltas, anchors, fh * 16, fw * 16, 1.0f, opt).boxes.size();
  state.counters["kept"] = static_cast<double>(kept);
}
BENCHMARK(BM_Proposals)->Arg(1)->Arg(0)->ArgNames({"training"})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace affctx

BENCHMARK_MAIN();
