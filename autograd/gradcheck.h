// Gradient checking against central finite differences, in double precision (PyTorch gradcheck's defaults:
// eps 1e-6, atol 1e-5, rtol 1e-3). The function under test maps input variables to one output variable of any
// shape; it is reduced to a scalar with a fixed random projection, so every output element is checked.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "autograd/variable.h"

namespace affctx {

struct GradcheckOptions {
  double eps = 1e-6;
  double atol = 1e-5;
  double rtol = 1e-3;
  uint64_t seed = 1234;
  // Inputs listed here are passed as constants (no gradient checked), e.g. integer-like targets.
  std::vector<size_t> constant_inputs;
};

struct GradcheckResult {
  bool ok = true;
  double max_abs_error = 0;
  int64_t checked = 0;
  std::string report;  // the first mismatches: input, element, analytic, numeric
};

using GradcheckFn = std::function<VariableD(const std::vector<VariableD>&)>;

GradcheckResult gradcheck(const GradcheckFn& f, const std::vector<TensorD>& inputs,
                          const GradcheckOptions& options = GradcheckOptions());

}  // namespace affctx
