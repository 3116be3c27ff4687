// Stochastic gradient descent with momentum and weight decay over named parameters, in the PyTorch form:
//   v <- momentum * v + (g + weight_decay * decay_mult * w)
//   w <- w - lr * lr_mult * v
// (Caffe folds lr into v instead: v <- m*v + lr*lr_mult*(g + wd*w); w <- w - v. The two agree while lr is constant;
// at a schedule step the PyTorch form lets the whole velocity feel the new rate at once.)
// Parameter groups are name-prefix rules with lr and decay multipliers; lr_mult 0 freezes a parameter: it is never
// updated, gets no momentum buffer, and frozen(name) lets the trainer turn its gradient off altogether.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "layers/module.h"
#include "model/name_rules.h"

namespace affctx {
namespace train {

struct SgdOptions {
  float momentum = 0.9f;
  float weight_decay = 0.0005f;
  // Global L2 norm limit over all updated gradients (before weight decay); 0 turns clipping off.
  float clip_grad_norm = 0.0f;
};

// What one step did: the global gradient norm before clipping and whether it was clipped.
struct SgdStepStats {
  double grad_norm = 0.0;
  bool clipped = false;
  int updated = 0;  // parameters updated (frozen ones and those without a gradient are skipped)
};

using NamedTensors = std::vector<std::pair<std::string, Tensor>>;

class Sgd {
 public:
  // `params` are shared handles: step() updates the network's own tensors in place. Throws std::invalid_argument
  // for duplicate names, negative multipliers or options out of range.
  Sgd(std::vector<NamedParameter> params, SgdOptions options, std::vector<ParamGroupRule> rules = {});

  // One update with base learning rate `lr`. Parameters whose gradient is undefined are skipped. A non-finite
  // gradient throws std::runtime_error naming the parameter before any weight is touched.
  SgdStepStats step(float lr);
  // Drops every parameter's gradient, so the next backward starts from nothing.
  void zero_grad();

  float lr_mult(const std::string& name) const;
  float decay_mult(const std::string& name) const;
  bool frozen(const std::string& name) const { return lr_mult(name) == 0.0f; }
  // Sets requires_grad(false) on every frozen parameter, so backward does not compute their gradients.
  void disable_frozen_gradients();

  // Momentum buffers by parameter name (only parameters that have been updated at least once), sharing storage
  // with the optimizer: clone before mutating.
  NamedTensors state() const;
  // Restores buffers saved by state(). Throws std::runtime_error listing every unknown name, frozen parameter and
  // shape mismatch at once.
  void load_state(const NamedTensors& buffers);

  const SgdOptions& options() const { return options_; }

 private:
  struct Slot {
    std::string name;
    Variable param;
    float lr_mult;
    float decay_mult;
    Tensor velocity;  // undefined until the first update
  };
  const Slot* find(const std::string& name) const;

  std::vector<Slot> slots_;
  SgdOptions options_;
  std::vector<ParamGroupRule> rules_;
};

}  // namespace train
}  // namespace affctx
