// `affctx bench ops`: times the engine's heavy ops (conv2d, conv_transpose2d, matmul) forward and backward at the

// shapes VGG-16 and the mask branch run, as the median of repeated runs after a warm-up. scripts/compare_torch.py
// reads the --json output and runs the same cases in PyTorch.
#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/command.h"
#include "apps/process_cpu_time.h"
#include "autograd/ops.h"
#include "core/statistics.h"

namespace affctx::apps {
namespace {

static GroupRegistration bench_group("bench", "Time the engine's ops and the network");

struct BenchCase {
  std::string op;     // conv2d, conv_transpose2d, matmul
  std::string shape;  // the key compare_torch.py matches on
  double flops_forward;
  double flops_backward;
  // Makes the inputs (only for the cases that run), then returns the forward; the forward returns the closure
  // that runs its backward.
  std::function<std::function<std::function<void()>()>()> prepare;
};

std::string dims(const Shape& s) {
  std::ostringstream out;
  out << "[";
  for (size_t i = 0; i < s.size(); ++i) out << (i ? "," : "") << s[i];
  out << "]";
  return out.str();
}

Tensor random(const Shape& shape, Rng& rng) {
  Tensor t(shape);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = static_cast<float>(rng.uniform(-1, 1));
  return t;
}

// y = op(inputs) with every input needing a gradient, as in training; the backward seeds y with fixed noise.
template <typename Op>
std::function<std::function<std::function<void()>()>()> graph_case(std::vector<Shape> shapes, Op op) {
  return [shapes, op]() {
    auto rng = std::make_shared<Rng>(42);
    std::vector<Variable> inputs;
    for (const auto& s : shapes) inputs.emplace_back(random(s, *rng), true);
    auto seed = std::make_shared<Tensor>();
    return [inputs, op, seed, rng]() -> std::function<void()> {
      for (auto v : inputs) v.zero_grad();
      Variable y = op(inputs);
      if (!seed->defined()) *seed = random(y.shape(), *rng);
      return [y, seed]() { y.backward(*seed); };
    };
  };
}

BenchCase conv_case(int64_t c_in, int64_t c_out, int64_t h, int64_t w) {
  const Shape xs{1, c_in, h, w}, ws{c_out, c_in, 3, 3};
  const double flops = 2.0 * c_out * h * w * c_in * 9;
  auto op = [](const std::vector<Variable>& v) { return conv2d(v[0], v[1], v[2], Conv2dOptions::square(1, 1)); };
  return {"conv2d", dims(xs) + " w" + dims(ws) + " s1 p1", flops, 2 * flops, graph_case({xs, ws, {c_out}}, op)};
}

BenchCase deconv_case(int64_t c_in, int64_t c_out, int64_t h, int64_t w) {
  const Shape xs{1, c_in, h, w}, ws{c_in, c_out, 4, 4};
  const double flops = 2.0 * c_in * h * w * c_out * 16;
  auto op = [](const std::vector<Variable>& v) {
    return conv_transpose2d(v[0], v[1], v[2], ConvTranspose2dOptions::square(2, 1));
  };
  return {"conv_transpose2d", dims(xs) + " w" + dims(ws) + " s2 p1", flops, 2 * flops,
          graph_case({xs, ws, {c_out}}, op)};
}

BenchCase gemm_case(int64_t n) {
  const double flops = 2.0 * n * n * n;
  auto op = [](const std::vector<Variable>& v) { return matmul(v[0], v[1]); };
  return {"matmul", dims({n, n}) + "x" + dims({n, n}), flops, 2 * flops, graph_case({{n, n}, {n, n}}, op)};
}

struct BenchOpsOptions {
  bool json = false;
  int repeats = 10;
  int warmup = 2;
  int threads = 2;
  std::string filter;
};

void run_bench_ops(const BenchOpsOptions& opt) {
  if (opt.repeats < 1 || opt.warmup < 0 || opt.threads < 1)
    throw std::runtime_error("bench ops: --repeats and --threads must be >= 1, --warmup >= 0");
  omp_set_num_threads(opt.threads);
  Eigen::setNbThreads(opt.threads);
  const std::vector<BenchCase> cases = {conv_case(64, 64, 120, 160), conv_case(128, 128, 60, 80),
                                        conv_case(256, 256, 30, 40), conv_case(512, 512, 15, 20),
                                        conv_case(16, 16, 240, 320), deconv_case(128, 128, 30, 30),
                                        gemm_case(1024)};

  using clock = std::chrono::steady_clock;
  nlohmann::json results = nlohmann::json::array();
  if (!opt.json) {
    std::cout << "threads " << opt.threads << ", median of " << opt.repeats << " runs after " << opt.warmup
              << " warm-up\n"
              << std::left << std::setw(18) << "op" << std::setw(40) << "shape" << std::right << std::setw(11)
              << "forward_s" << std::setw(11) << "backward_s" << std::setw(10) << "fwd GF/s" << std::setw(10)
              << "bwd GF/s" << std::setw(10) << "GF/s" << std::setw(10) << "fwd cpu" << std::setw(10) << "bwd cpu\n";
  }
  for (const auto& c : cases) {
    if (!opt.filter.empty() && (c.op + " " + c.shape).find(opt.filter) == std::string::npos) continue;
    const auto forward = c.prepare();
    std::vector<double> fwd, bwd, fwd_cpu, bwd_cpu;
    for (int r = 0; r < opt.warmup + opt.repeats; ++r) {
      const double c0 = process_cpu_seconds();
      const auto t0 = clock::now();
      auto backward = forward();
      const auto t1 = clock::now();
      const double c1 = process_cpu_seconds();
      backward();
      const auto t2 = clock::now();
      const double c2 = process_cpu_seconds();
      if (r < opt.warmup) continue;
      fwd.push_back(std::chrono::duration<double>(t1 - t0).count());
      bwd.push_back(std::chrono::duration<double>(t2 - t1).count());
      fwd_cpu.push_back(c1 - c0);
      bwd_cpu.push_back(c2 - c1);
    }
    const double f = median(fwd), b = median(bwd);
    const double gflops = (c.flops_forward + c.flops_backward) / (f + b) * 1e-9;
    results.push_back({{"op", c.op}, {"shape", c.shape}, {"forward_s", f}, {"backward_s", b},
                       {"gflops", gflops}, {"forward_gflops", c.flops_forward / f * 1e-9},
                       {"backward_gflops", c.flops_backward / b * 1e-9}, {"threads", opt.threads},
                       {"forward_cpu_s", median(fwd_cpu)}, {"backward_cpu_s", median(bwd_cpu)}});
    if (!opt.json) {
      std::cout << std::left << std::setw(18) << c.op << std::setw(40) << c.shape << std::right << std::fixed
                << std::setprecision(5) << std::setw(11) << f << std::setw(11) << b << std::setprecision(1)
                << std::setw(10) << c.flops_forward / f * 1e-9 << std::setw(10) << c.flops_backward / b * 1e-9
                << std::setw(10) << gflops << std::setprecision(4) << std::setw(10) << median(fwd_cpu)
                << std::setw(10) << median(bwd_cpu) << "\n" << std::flush;
    }
  }
  if (opt.json) std::cout << results.dump(2) << "\n";
}

static Registration bench_ops_command("bench ops", "Time conv2d, conv_transpose2d and matmul forward and backward", [](CLI::App& sub) {
  auto opt = std::make_shared<BenchOpsOptions>();
  sub.add_flag("--json", opt->json, "Print one JSON object per case instead of a table");
  sub.add_option("--repeats", opt->repeats, "Timed runs per case (the median is reported)")->capture_default_str();
  sub.add_option("--warmup", opt->warmup, "Untimed runs before the timed ones")->capture_default_str();
  sub.add_option("--threads", opt->threads, "OpenMP / Eigen threads")->capture_default_str();
  sub.add_option("--filter", opt->filter, "Only the cases whose 'op shape' contains this text");
  sub.callback([opt] { run_bench_ops(*opt); });
});

}  // namespace
}  // namespace affctx::apps
