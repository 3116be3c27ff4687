// Module: a piece of network that owns named parameters and child modules. Parameter names are dotted paths
// ("backbone.conv3_1.weight") so weights save, load and freeze by name. Modules are not copyable: children are
// registered by reference and must outlive nothing but their parent (they are usually its members).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "autograd/variable.h"

namespace affctx {

using NamedParameter = std::pair<std::string, Variable>;

class Module {
 public:
  Module() = default;
  virtual ~Module() = default;
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;

  // Every parameter of this module and its children, in registration order, named relative to this module.
  std::vector<NamedParameter> named_parameters() const;
  // Training mode (dropout on, sampling of targets) for this module and its children.
  void train(bool on);
  bool training() const { return training_; }

 protected:
  // Registers a leaf parameter (requires_grad = true) holding `value`; returns the handle to use in forward.
  Variable register_parameter(const std::string& name, Tensor value);
  void register_module(const std::string& name, Module& child);

 private:
  std::vector<NamedParameter> params_;
  std::vector<std::pair<std::string, Module*>> children_;
  bool training_ = true;
};

}  // namespace affctx
