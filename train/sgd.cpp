#include "train/sgd.h"

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace affctx {
namespace train {
namespace {

bool prefix_matches(const std::string& prefix, const std::string& name) {
  if (prefix.empty()) return true;
  if (name.compare(0, prefix.size(), prefix) != 0) return false;
  return name.size() == prefix.size() || name[prefix.size()] == '.';
}

const ParamGroupRule* best_rule(const std::vector<ParamGroupRule>& rules, const std::string& name) {
  const ParamGroupRule* best = nullptr;
  for (const ParamGroupRule& rule : rules) {
    if (prefix_matches(rule.prefix, name) && (!best || rule.prefix.size() > best->prefix.size())) best = &rule;
  }
  return best;
}

}  // namespace

Sgd::Sgd(std::vector<NamedParameter> params, SgdOptions options, std::vector<ParamGroupRule> rules)
    : options_(options), rules_(std::move(rules)) {
  if (!(options_.momentum >= 0.0f && options_.momentum < 1.0f))
    throw std::invalid_argument("sgd: momentum must be in [0, 1), got " + std::to_string(options_.momentum));
  if (!(options_.weight_decay >= 0.0f))
    throw std::invalid_argument("sgd: weight_decay must be >= 0, got " + std::to_string(options_.weight_decay));
  if (!(options_.clip_grad_norm >= 0.0f))
    throw std::invalid_argument("sgd: clip_grad_norm must be >= 0 (0 = off), got " +
                                std::to_string(options_.clip_grad_norm));
  for (const ParamGroupRule& rule : rules_) {
    if (!(rule.lr_mult >= 0.0f) || !(rule.decay_mult >= 0.0f))
      throw std::invalid_argument("sgd: parameter group '" + rule.prefix + "' has a negative multiplier");
  }
  std::set<std::string> seen;
  for (auto& [name, param] : params) {
    if (!seen.insert(name).second) throw std::invalid_argument("sgd: duplicate parameter name '" + name + "'");
    if (!param.defined()) throw std::invalid_argument("sgd: parameter '" + name + "' is undefined");
    const ParamGroupRule* rule = best_rule(rules_, name);
    slots_.push_back({name, param, rule ? rule->lr_mult : 1.0f, rule ? rule->decay_mult : 1.0f, Tensor()});
  }
}

const Sgd::Slot* Sgd::find(const std::string& name) const {
  for (const Slot& slot : slots_)
    if (slot.name == name) return &slot;
  return nullptr;
}

float Sgd::lr_mult(const std::string& name) const {
  if (const Slot* slot = find(name)) return slot->lr_mult;
  const ParamGroupRule* rule = best_rule(rules_, name);
  return rule ? rule->lr_mult : 1.0f;
}

float Sgd::decay_mult(const std::string& name) const {
  if (const Slot* slot = find(name)) return slot->decay_mult;
  const ParamGroupRule* rule = best_rule(rules_, name);
  return rule ? rule->decay_mult : 1.0f;
}

void Sgd::disable_frozen_gradients() {
  for (Slot& slot : slots_) {
    if (slot.lr_mult == 0.0f) {
      slot.param.set_requires_grad(false);
      slot.param.zero_grad();
    }
  }
}

SgdStepStats Sgd::step(float lr) {
  SgdStepStats stats;
  // The norm is taken in double over every gradient that will be applied; it also catches NaN/inf before any
  // weight changes, so a bad batch never corrupts the model.
  double sum_sq = 0.0;
  for (const Slot& slot : slots_) {
    if (slot.lr_mult == 0.0f || !slot.param.grad().defined()) continue;
    const Tensor& g = slot.param.grad();
    double local = 0.0;
    for (int64_t i = 0; i < g.numel(); ++i) local += double(g[i]) * double(g[i]);
    if (!std::isfinite(local))
      throw std::runtime_error("sgd: gradient of '" + slot.name + "' is not finite (NaN or inf)");
    sum_sq += local;
  }
  stats.grad_norm = std::sqrt(sum_sq);
  float grad_scale = 1.0f;
  if (options_.clip_grad_norm > 0.0f && stats.grad_norm > options_.clip_grad_norm) {
    grad_scale = static_cast<float>(options_.clip_grad_norm / stats.grad_norm);
    stats.clipped = true;
  }

  const float momentum = options_.momentum;
  for (Slot& slot : slots_) {
    if (slot.lr_mult == 0.0f || !slot.param.grad().defined()) continue;
    Tensor& w = slot.param.mutable_value();
    const Tensor& g = slot.param.grad();
    if (!slot.velocity.defined()) slot.velocity = Tensor(w.shape());
    float* v = slot.velocity.data();
    float* wp = w.data();
    const float* gp = g.data();
    const float decay = options_.weight_decay * slot.decay_mult;
    const float step_size = lr * slot.lr_mult;
    const int64_t n = w.numel();
    for (int64_t i = 0; i < n; ++i) {
      v[i] = momentum * v[i] + (grad_scale * gp[i] + decay * wp[i]);
      wp[i] -= step_size * v[i];
    }
    ++stats.updated;
  }
  return stats;
}

void Sgd::zero_grad() {
  for (Slot& slot : slots_) slot.param.zero_grad();
}

NamedTensors Sgd::state() const {
  NamedTensors out;
  for (const Slot& slot : slots_)
    if (slot.velocity.defined()) out.emplace_back(slot.name, slot.velocity);
  return out;
}

void Sgd::load_state(const NamedTensors& buffers) {
  std::ostringstream problems;
  int count = 0;
  for (const auto& [name, tensor] : buffers) {
    const Slot* slot = find(name);
    if (!slot) {
      problems << "\n  " << name << ": no such parameter";
      ++count;
    } else if (slot->lr_mult == 0.0f) {
      problems << "\n  " << name << ": parameter is frozen (lr_mult 0) and keeps no momentum";
      ++count;
    } else if (tensor.shape() != slot->param.shape()) {
      problems << "\n  " << name << ": shape " << shape_str(tensor.shape()) << ", parameter has "
               << shape_str(slot->param.shape());
      ++count;
    }
  }
  if (count > 0)
    throw std::runtime_error("sgd: cannot restore optimizer state, " + std::to_string(count) + " problem(s):" +
                             problems.str());
  for (Slot& slot : slots_) slot.velocity = Tensor();
  for (const auto& [name, tensor] : buffers) const_cast<Slot*>(find(name))->velocity = tensor.clone();
}

}  // namespace train
}  // namespace affctx
