// Reverse-mode automatic differentiation.
//
// A VariableT<T> is a handle to a value tensor, its gradient, and (when it was produced by an op while gradients
// were enabled) the Node that produced it. A Node holds its inputs and a backward closure, written by each op next
// to its forward code; the closure receives the gradient of the op's output and hands the gradient of each input
// that needs one to a GradSink, which accumulates it. backward() walks the graph iteratively (no recursion, so
// 10,000-node chains are fine), accumulates into leaf gradients, and releases the graph afterwards unless asked to
// keep it. Closures must capture raw tensors, never Variables: capturing the op's own output would make a cycle.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "autograd/tensor.h"

namespace affctx {

template <typename T>
struct Node;

template <typename T>
struct VarImpl {
  TensorT<T> value;
  TensorT<T> grad;  // undefined until something is accumulated into it
  bool requires_grad = false;
  bool retain_grad = false;      // keep the gradient of a non-leaf after backward
  bool graph_released = false;   // set when backward() freed the node that produced this value
  std::shared_ptr<Node<T>> grad_fn;
};

template <typename T>
using VarImplPtr = std::shared_ptr<VarImpl<T>>;

// Receives the gradients of an op's inputs from its backward closure.
template <typename T>
class GradSink {
 public:
  GradSink(Node<T>& node) : node_(node) {}
  // Whether input i needs a gradient; closures skip the work for inputs that do not.
  bool needs(size_t i) const;
  // Accumulates g into input i's gradient (g must have that input's shape). g may alias other tensors: the
  // engine copies before accumulating into shared storage.
  void add(size_t i, TensorT<T> g);

 private:
  Node<T>& node_;
};

template <typename T>
using BackwardFn = std::function<void(const TensorT<T>& grad_out, GradSink<T>& sink)>;

template <typename T>
struct Node {
  const char* op = "";
  std::vector<VarImplPtr<T>> inputs;
  std::vector<bool> needs_grad;
  BackwardFn<T> backward;
  // Frees long chains iteratively: a recursive chain of shared_ptr destructors would overflow the stack.
  ~Node();
};

// Accumulates g into `grad` without ever writing into storage that another tensor shares.
template <typename T>
void accumulate_grad(TensorT<T>& grad, const TensorT<T>& g);

template <typename T>
class VariableT {
 public:
  VariableT() = default;
  explicit VariableT(TensorT<T> value, bool requires_grad = false);
  explicit VariableT(VarImplPtr<T> impl) : impl_(std::move(impl)) {}

  bool defined() const { return static_cast<bool>(impl_); }
  const TensorT<T>& value() const { return impl_->value; }
  TensorT<T>& mutable_value() { return impl_->value; }
  const TensorT<T>& grad() const { return impl_->grad; }
  TensorT<T>& mutable_grad() { return impl_->grad; }
  const Shape& shape() const { return impl_->value.shape(); }
  int64_t size(int axis) const { return impl_->value.size(axis); }
  int dim() const { return impl_->value.dim(); }
  int64_t numel() const { return impl_->value.numel(); }
  T item() const { return impl_->value.item(); }
  bool requires_grad() const { return impl_ && impl_->requires_grad; }
  void set_requires_grad(bool r) { impl_->requires_grad = r; }
  void retain_grad() { impl_->retain_grad = true; }
  bool is_leaf() const { return !impl_->grad_fn; }
  // Drops the gradient (the next backward starts from nothing).
  void zero_grad() { impl_->grad = TensorT<T>(); }
  // A new leaf sharing this value, cut off from the graph.
  VariableT detach() const { return VariableT(impl_->value, false); }
  const VarImplPtr<T>& impl() const { return impl_; }

  // Backpropagates from this variable. A one-element output needs no seed (it is 1); otherwise pass the
  // gradient of the output. keep_graph keeps the nodes so backward can run through them again.
  void backward(const TensorT<T>& seed = TensorT<T>(), bool keep_graph = false) const;

 private:
  VarImplPtr<T> impl_;
};

using Variable = VariableT<float>;
using VariableD = VariableT<double>;

// Whether ops record the graph on this thread (true by default).
bool grad_enabled();

// Turns graph recording off for its scope: inference, target computation, finite differences.
class NoGradGuard {
 public:
  NoGradGuard();
  ~NoGradGuard();
  NoGradGuard(const NoGradGuard&) = delete;
  NoGradGuard& operator=(const NoGradGuard&) = delete;

 private:
  bool previous_;
};

// Wraps an op's forward result: when gradients are enabled and an input requires one, records a Node with the
// inputs and the backward closure; otherwise returns a plain value and drops the closure (and what it saved).
// Inputs may include undefined variables (an absent bias): they never need a gradient.
template <typename T>
VariableT<T> make_result(TensorT<T> value, const std::vector<VariableT<T>>& inputs, BackwardFn<T> backward,
                         const char* op);

extern template class VariableT<float>;
extern template class VariableT<double>;

}  // namespace affctx
