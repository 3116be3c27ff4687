// Rng: a seeded random source owned by its caller (no global hidden state), so runs are reproducible and a
// checkpoint can store and restore the exact state.
#pragma once

#include <cstdint>
#include <random>
#include <string>

namespace affctx {

class Rng {
 public:
  explicit Rng(uint64_t seed = 0) : engine_(seed) {}
  void seed(uint64_t s) { engine_.seed(s); }
  double uniform(double lo = 0.0, double hi = 1.0) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
  double normal(double mean = 0.0, double stddev = 1.0) { return std::normal_distribution<double>(mean, stddev)(engine_); }
  // Uniform integer in [lo, hi].
  int64_t uniform_int(int64_t lo, int64_t hi) { return std::uniform_int_distribution<int64_t>(lo, hi)(engine_); }
  bool bernoulli(double p) { return uniform() < p; }
  uint64_t next() { return engine_(); }
  std::mt19937_64& engine() { return engine_; }
  // The full engine state as text, and back (for checkpoints).
  std::string state() const;
  void set_state(const std::string& state);

 private:
  std::mt19937_64 engine_;
};

}  // namespace affctx
