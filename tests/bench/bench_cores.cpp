// What the cores of this machine give when they all work at once: a register-only FMA loop (no memory traffic)
// and a memory triad (3 x 64 MB), each on one thread alone, then on N threads started together as a team (the
// slowest thread sets the pace, as in synchronous data-parallel training). Where vCPUs share physical cores, or
// the host gives them unequal time, the team stays below N x one thread, and no parallel code (ranks, threads)
// beats that ratio; scripts/bench_ranks.sh runs this beside the training measurement.
// Usage: bench_cores [--threads N] [--seconds S]   (N: default the hardware threads; S: about how long a kernel runs)
#include <immintrin.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

// FLOPs per call: 8 independent chains x `n` fused multiply-adds of 8 floats.
double fma_kernel(long n) {
#if defined(__AVX2__) && defined(__FMA__)
  __m256 a[8];
  for (int i = 0; i < 8; ++i) a[i] = _mm256_set1_ps(1.0f + static_cast<float>(i) * 1e-3f);
  const __m256 b = _mm256_set1_ps(0.999999f), c = _mm256_set1_ps(1e-6f);
  for (long k = 0; k < n; ++k)
    for (int i = 0; i < 8; ++i) a[i] = _mm256_fmadd_ps(a[i], b, c);
  float out[8], sum = 0;
  for (int i = 0; i < 8; ++i) {
    _mm256_storeu_ps(out, a[i]);
    sum += out[0];
  }
  return sum;
#else
  float a[64];
  for (int i = 0; i < 64; ++i) a[i] = 1.0f + static_cast<float>(i) * 1e-3f;
  for (long k = 0; k < n; ++k)
    for (int i = 0; i < 64; ++i) a[i] = a[i] * 0.999999f + 1e-6f;
  float sum = 0;
  for (float v : a) sum += v;
  return sum;
#endif
}

struct Triad {
  std::vector<float> a, b, c;
  explicit Triad(size_t n) : a(n, 1.0f), b(n, 2.0f), c(n, 0.0f) {}
  double run(int repeats) {
    for (int r = 0; r < repeats; ++r)
      for (size_t i = 0; i < a.size(); ++i) c[i] = a[i] + 1.0001f * b[i] + c[i] * 1e-9f;
    return c[c.size() / 2];
  }
};

// Runs `work(t)` on `threads` threads released together; returns each thread's seconds.
template <typename Work>
std::vector<double> together(int threads, Work work) {
  std::vector<double> seconds(threads);
  std::atomic<int> ready{0};
  std::vector<std::thread> team;
  for (int t = 0; t < threads; ++t)
    team.emplace_back([&, t] {
      ++ready;
      while (ready.load() < threads) std::this_thread::yield();
      const auto start = Clock::now();
      work(t);
      seconds[t] = std::chrono::duration<double>(Clock::now() - start).count();
    });
  for (std::thread& th : team) th.join();
  return seconds;
}

// One kernel alone, then on `threads` threads at once. Data-parallel ranks wait for the slowest, so the team's
// rate is threads x the work over the slowest thread's time; the table gives it against the one-thread rate.
template <typename Kernel>
void measure(const char* name, const char* unit, double amount_per_call, int threads, Kernel kernel) {
  const double alone = together(1, kernel)[0];
  const std::vector<double> team = together(threads, kernel);
  std::string each;
  for (double sec : team) {
    char part[32];
    std::snprintf(part, sizeof part, "%s%.2f", each.empty() ? "" : ", ", sec);
    each += part;
  }
  const double slowest = *std::max_element(team.begin(), team.end());
  const double single = amount_per_call / alone, together_rate = threads * amount_per_call / slowest;
  std::printf("| %s | %.2f s, %.2f %s | %s s | %.2f %s | %.2fx (time %.2fx) |\n", name, alone, single, unit,
              each.c_str(), together_rate, unit, together_rate / single, 1.0 / (together_rate / single));
}

}  // namespace

int main(int argc, char** argv) {
  int threads = static_cast<int>(std::thread::hardware_concurrency());
  double target_seconds = 2.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--threads" || arg == "--seconds") && i + 1 < argc) {
      const double value = std::atof(argv[++i]);
      if (!(value > 0)) {
        std::fprintf(stderr, "bench_cores: %s needs a positive number\n", arg.c_str());
        return 2;
      }
      if (arg == "--threads")
        threads = static_cast<int>(value);
      else
        target_seconds = value;
    } else {
      std::fprintf(stderr, "usage: bench_cores [--threads N] [--seconds S]\n");
      return 2;
    }
  }
  if (threads < 1) threads = 1;

  // Size each kernel to about target_seconds on one thread.
  volatile double sink = 0;
  long fma_n = 1 << 20;
  for (;;) {
    const double sec = together(1, [&](int) { sink = sink + fma_kernel(fma_n); })[0];
    if (sec > 0.2) {
      fma_n = static_cast<long>(fma_n * target_seconds / sec);
      break;
    }
    fma_n *= 4;
  }
  const size_t triad_n = size_t{16} << 20;  // 64 MB a vector
  std::vector<Triad> triads;
  for (int t = 0; t < threads; ++t) triads.emplace_back(triad_n);
  const double triad_once = together(1, [&](int) { sink = sink + triads[0].run(1); })[0];
  const int triad_repeats = std::max(1, static_cast<int>(target_seconds / triad_once));

  std::printf("%d thread(s) at once against one alone (each kernel about %.1f s on one thread)\n\n", threads,
              target_seconds);
  std::printf("| kernel | 1 thread alone | %d threads at once, each | together | against one thread |\n"
              "|---|---:|---:|---:|---:|\n",
              threads);
  measure("FMA, registers only", "GFLOP/s", 8.0 * 8 * 2 * static_cast<double>(fma_n) / 1e9, threads,
          [&](int) { sink = sink + fma_kernel(fma_n); });
  measure("triad, 3 x 64 MB", "GB/s", 16.0 * static_cast<double>(triad_n) * triad_repeats / 1e9, threads,
          [&](int t) { sink = sink + triads[t].run(triad_repeats); });
  return 0;
}
