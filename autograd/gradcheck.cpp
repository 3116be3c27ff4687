#include "autograd/gradcheck.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/random.h"

namespace affctx {
namespace {

double project(const TensorD& out, const TensorD& r) {
  double s = 0;
  for (int64_t i = 0; i < out.numel(); ++i) s += out[i] * r[i];
  return s;
}

}  // namespace

GradcheckResult gradcheck(const GradcheckFn& f, const std::vector<TensorD>& inputs,
                          const GradcheckOptions& options) {
  auto is_constant = [&](size_t i) {
    return std::find(options.constant_inputs.begin(), options.constant_inputs.end(), i) !=
           options.constant_inputs.end();
  };
  std::vector<TensorD> values;
  std::vector<VariableD> vars;
  for (size_t i = 0; i < inputs.size(); ++i) {
    values.push_back(inputs[i].clone());
    vars.emplace_back(values.back(), !is_constant(i));
  }
  VariableD out = f(vars);
  Rng rng(options.seed);
  TensorD r(out.shape());
  for (int64_t i = 0; i < r.numel(); ++i) r[i] = rng.uniform(-1.0, 1.0);
  out.backward(r);

  GradcheckResult result;
  std::ostringstream report;
  int reported = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    if (is_constant(i)) continue;
    const TensorD& analytic = vars[i].grad();
    for (int64_t k = 0; k < values[i].numel(); ++k) {
      const double saved = values[i][k];
      double plus, minus;
      {
        NoGradGuard no_grad;
        values[i][k] = saved + options.eps;
        plus = project(f(vars).value(), r);
        values[i][k] = saved - options.eps;
        minus = project(f(vars).value(), r);
        values[i][k] = saved;
      }
      const double numeric = (plus - minus) / (2 * options.eps);
      const double a = analytic.defined() ? analytic[k] : 0.0;
      const double err = std::abs(a - numeric);
      result.max_abs_error = std::max(result.max_abs_error, err);
      ++result.checked;
      if (!(err <= options.atol + options.rtol * std::abs(numeric))) {
        result.ok = false;
        if (reported++ < 10)
          report << "input " << i << " element " << k << ": analytic " << a << " numeric " << numeric << "\n";
      }
    }
  }
  result.report = report.str();
  return result;
}

}  // namespace affctx
