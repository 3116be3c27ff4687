// `affctx selftest`: a quick health check of the autograd engine on this machine. It trains a tiny two-layer
// classifier built from the engine's primitive ops (the loss must fall), gradient-checks a set of ops and the
// whole network in double, and checks that training steps free what they allocate. One PASS/FAIL line per
// check; the command fails (non-zero exit) when any check fails.
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/command.h"
#include "autograd/gradcheck.h"
#include "autograd/ops.h"

namespace affctx::apps {
namespace {

struct CheckOutcome {
  bool ok = false;
  std::string detail;
};

template <typename T>
TensorT<T> uniform_tensor(const Shape& shape, Rng& rng, double lo, double hi) {
  TensorT<T> t(shape);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = static_cast<T>(rng.uniform(lo, hi));
  return t;
}

// x: [N, in], weight: [out, in], bias: [out] -> [N, out]; written as broadcast mul + sum so it needs no GEMM.
template <typename T>
Var<T> dense(const Var<T>& x, const Var<T>& weight, const Var<T>& bias) {
  const int64_t n = x.size(0), in = x.size(1), out = weight.size(0);
  Var<T> prod = mul(reshape(x, {n, 1, in}), reshape(weight, {1, out, in}));  // [N, out, in]
  return add(sum(prod, {-1}), bias);
}

// The tiny network: dense -> relu -> dense -> logits [N, classes].
template <typename T>
struct TinyNet {
  Var<T> w1, b1, w2, b2;
  TinyNet(int64_t in, int64_t hidden, int64_t classes, Rng& rng)
      : w1(uniform_tensor<T>({hidden, in}, rng, -0.8, 0.8), true),
        b1(uniform_tensor<T>({hidden}, rng, -0.1, 0.1), true),
        w2(uniform_tensor<T>({classes, hidden}, rng, -0.8, 0.8), true),
        b2(uniform_tensor<T>({classes}, rng, -0.1, 0.1), true) {}
  Var<T> forward(const Var<T>& x) const { return dense(relu(dense(x, w1, b1)), w2, b2); }
  std::vector<Var<T>> parameters() const { return {w1, b1, w2, b2}; }
};

// Points in the plane labelled by quadrant: a problem a linear model cannot solve but a ReLU layer can.
void make_quadrants(int64_t n, Rng& rng, Tensor& x, std::vector<int>& labels) {
  x = Tensor({n, 2});
  labels.resize(n);
  for (int64_t i = 0; i < n; ++i) {
    const double a = rng.uniform(-1, 1), b = rng.uniform(-1, 1);
    x[2 * i] = static_cast<float>(a);
    x[2 * i + 1] = static_cast<float>(b);
    labels[i] = (a > 0 ? 1 : 0) + (b > 0 ? 2 : 0);
  }
}

CheckOutcome check_training(Rng& rng) {
  Tensor x;
  std::vector<int> labels;
  make_quadrants(128, rng, x, labels);
  TinyNet<float> net(2, 16, 4, rng);
  const double lr = 0.5;
  double first = 0, last = 0;
  for (int step = 0; step < 300; ++step) {
    Variable loss = softmax_cross_entropy(net.forward(Variable(x)), labels);
    loss.backward();
    if (step == 0) first = loss.item();
    last = loss.item();
    for (Variable p : net.parameters()) {
      Tensor& v = p.mutable_value();
      const Tensor& g = p.grad();
      for (int64_t i = 0; i < v.numel(); ++i) v[i] -= static_cast<float>(lr * g[i]);
      p.zero_grad();
    }
  }
  char buf[128];
  std::snprintf(buf, sizeof buf, "cross-entropy %.4f -> %.4f after 300 SGD steps", first, last);
  return {last < 0.5 * first, buf};
}

CheckOutcome check_memory(Rng& rng) {
  Tensor x;
  std::vector<int> labels;
  make_quadrants(32, rng, x, labels);
  TinyNet<float> net(2, 8, 4, rng);
  auto step = [&] {
    softmax_cross_entropy(dropout(net.forward(Variable(x)), 0.1, true, rng), labels).backward();
    for (Variable p : net.parameters()) p.zero_grad();
  };
  step();
  const int64_t before = tensor_live_bytes();
  for (int i = 0; i < 200; ++i) step();
  const int64_t after = tensor_live_bytes();
  return {after == before, "live tensor bytes " + std::to_string(before) + " -> " + std::to_string(after) +
                               " over 200 steps"};
}

CheckOutcome check_gradient(const GradcheckFn& f, const std::vector<TensorD>& inputs) {
  const GradcheckResult r = gradcheck(f, inputs);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%lld elements, max abs error %.2e", static_cast<long long>(r.checked),
                r.max_abs_error);
  std::string detail = buf;
  if (!r.ok) detail += "\n" + r.report;
  return {r.ok && r.checked > 0, detail};
}

using V = std::vector<VariableD>;

struct Check {
  std::string name;
  std::function<CheckOutcome()> run;
};

std::vector<Check> make_checks(uint64_t seed) {
  auto rng = std::make_shared<Rng>(seed);
  auto r = [rng](const Shape& s, double lo = -1, double hi = 1) { return uniform_tensor<double>(s, *rng, lo, hi); };
  std::vector<Check> checks;
  checks.push_back({"train tiny network (float)", [rng] { return check_training(*rng); }});
  checks.push_back({"training steps free their memory", [rng] { return check_memory(*rng); }});
  checks.push_back({"gradcheck add/mul with broadcasting", [r] {
    return check_gradient([](const V& v) { return mul(add(v[0], v[1]), v[2]); },
                          {r({2, 3, 4}), r({3, 1}), r({2, 1, 4})});
  }});
  checks.push_back({"gradcheck div, exp, log, sqrt, sigmoid", [r] {
    return check_gradient([](const V& v) { return div(sigmoid(v[0]), sqrt(exp(log(v[1])))); },
                          {r({3, 5}), r({5}, 0.5, 2.0)});
  }});
  checks.push_back({"gradcheck sum/mean along axes", [r] {
    return check_gradient([](const V& v) { return add(sum(v[0], {1}), mean(v[0], {-2}, false)); }, {r({3, 4, 5})});
  }});
  checks.push_back({"gradcheck permute, slice, concat, index_select", [r] {
    return check_gradient([](const V& v) {
      Var<double> p = permute(v[0], {2, 0, 1});  // [5, 3, 4]
      return concat<double>({slice(p, 0, 1, 5, 2), index_select(p, 0, {4, 4, 0})}, 0);
    }, {r({3, 4, 5})});
  }});
  checks.push_back({"gradcheck softmax, log_softmax", [r] {
    return check_gradient([](const V& v) { return mul(softmax(v[0], 1), log_softmax(v[0], -1)); }, {r({2, 3, 4})});
  }});
  checks.push_back({"gradcheck losses", [r] {
    const TensorD t01 = r({4, 3}, 0, 1), sm_target = r({4, 3}, 0, 0.05);
    return check_gradient([t01, sm_target](const V& v) {
      return add(add(softmax_cross_entropy(v[0], {2, -1, 0, 1}), bce_with_logits(v[0], t01)),
                 add(smooth_l1(v[0], sm_target, 1.0), kl_div(v[0], softmax(VariableD(t01), 1).value(), 1)));
    }, {r({4, 3}, -2, 2)});
  }});
  checks.push_back({"gradcheck tiny network (double)", [rng] {
    TinyNet<double> net(3, 5, 4, *rng);
    const TensorD x = uniform_tensor<double>({6, 3}, *rng, -1, 1);
    return check_gradient([x](const V& v) {
      return softmax_cross_entropy(dense(relu(dense(VariableD(x), v[0], v[1])), v[2], v[3]), {0, 1, 2, 3, 1, -1});
    }, {net.w1.value(), net.b1.value(), net.w2.value(), net.b2.value()});
  }});
  return checks;
}

struct SelftestOptions {
  uint64_t seed = 1;
};

const Registration selftest_command("selftest", "check the autograd engine: train a tiny network, gradient checks, memory",
                       [](CLI::App& sub) {
  auto opt = std::make_shared<SelftestOptions>();
  sub.add_option("--seed", opt->seed, "random seed of the test data and weights")->capture_default_str();
  sub.callback([opt] {
    int failed = 0, total = 0;
    for (const Check& check : make_checks(opt->seed)) {
      ++total;
      const auto start = std::chrono::steady_clock::now();
      CheckOutcome outcome;
      try {
        outcome = check.run();
      } catch (const std::exception& e) {
        outcome = {false, std::string("threw: ") + e.what()};
      }
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      if (!outcome.ok) ++failed;
      std::printf("%s  %-48s %s (%.0f ms)\n", outcome.ok ? "PASS" : "FAIL", check.name.c_str(), outcome.detail.c_str(),
                  ms);
    }
    std::printf("%d of %d checks passed\n", total - failed, total);
    std::fflush(stdout);
    if (failed) throw std::runtime_error("selftest: " + std::to_string(failed) + " check(s) failed");
  });
});

}  // namespace
}  // namespace affctx::apps
