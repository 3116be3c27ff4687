#include "layers/module.h"

#include <stdexcept>

namespace affctx {

std::vector<NamedParameter> Module::named_parameters() const {
  std::vector<NamedParameter> out = params_;
  for (const auto& [prefix, child] : children_)
    for (auto& [name, var] : child->named_parameters()) out.emplace_back(prefix + "." + name, var);
  return out;
}

void Module::train(bool on) {
  training_ = on;
  for (auto& child : children_) child.second->train(on);
}

Variable Module::register_parameter(const std::string& name, Tensor value) {
  for (const auto& p : params_)
    if (p.first == name) throw std::logic_error("Module: parameter '" + name + "' registered twice");
  Variable v(std::move(value), true);
  params_.emplace_back(name, v);
  return v;
}

void Module::register_module(const std::string& name, Module& child) {
  for (const auto& c : children_)
    if (c.first == name) throw std::logic_error("Module: child '" + name + "' registered twice");
  children_.emplace_back(name, &child);
}

}  // namespace affctx
