// The backward pass and graph bookkeeping. Ops live in ops_*.cpp; this file knows nothing about any op.
#include <unordered_set>

#include "autograd/variable.h"

namespace affctx {
namespace {
thread_local bool g_grad_enabled = true;
}  // namespace

bool grad_enabled() { return g_grad_enabled; }
NoGradGuard::NoGradGuard() : previous_(g_grad_enabled) { g_grad_enabled = false; }
NoGradGuard::~NoGradGuard() { g_grad_enabled = previous_; }

template <typename T>
void accumulate_grad(TensorT<T>& grad, const TensorT<T>& g) {
  if (!grad.defined()) {
    grad = g;  // share: a later accumulation copies first if the storage is shared
    return;
  }
  if (grad.storage_shared()) grad = grad.clone();
  grad.add_(g);
}

template <typename T>
bool GradSink<T>::needs(size_t i) const {
  return i < node_.needs_grad.size() && node_.needs_grad[i];
}

template <typename T>
void GradSink<T>::add(size_t i, TensorT<T> g) {
  if (!needs(i)) return;
  VarImpl<T>& in = *node_.inputs[i];
  check_shape(g.shape() == in.value.shape(), node_.op,
              "backward produced gradient " + shape_str(g.shape()) + " for input " + std::to_string(i) +
                  " of shape " + shape_str(in.value.shape()));
  accumulate_grad(in.grad, g);
}

template <typename T>
Node<T>::~Node() {
  // Take over the inputs whose last owner is this node and dismantle their nodes here, one level at a time.
  std::vector<VarImplPtr<T>> pending = std::move(inputs);
  while (!pending.empty()) {
    VarImplPtr<T> v = std::move(pending.back());
    pending.pop_back();
    if (v && v.use_count() == 1 && v->grad_fn && v->grad_fn.use_count() == 1) {
      for (auto& in : v->grad_fn->inputs) pending.push_back(std::move(in));
      v->grad_fn->inputs.clear();
    }
    // v (and its now input-less node) is destroyed here without recursing.
  }
}

template <typename T>
VariableT<T>::VariableT(TensorT<T> value, bool requires_grad) : impl_(std::make_shared<VarImpl<T>>()) {
  impl_->value = std::move(value);
  impl_->requires_grad = requires_grad;
}

template <typename T>
void VariableT<T>::backward(const TensorT<T>& seed, bool keep_graph) const {
  check_shape(defined(), "backward", "called on an undefined variable");
  if (impl_->graph_released)
    throw std::logic_error("backward: the graph behind this variable was already released by an earlier "
                           "backward(); pass keep_graph=true to the first call to run backward twice");
  if (!impl_->requires_grad)
    throw std::logic_error("backward: the variable does not require a gradient (no input requires one)");
  TensorT<T> root_grad = seed;
  if (!root_grad.defined()) {
    check_shape(impl_->value.numel() == 1, "backward",
                "a seed gradient is needed for a non-scalar output " + shape_str(impl_->value.shape()));
    root_grad = TensorT<T>(impl_->value.shape(), T(1));
  }
  check_shape(root_grad.shape() == impl_->value.shape(), "backward",
              "seed " + shape_str(root_grad.shape()) + " does not match output " + shape_str(impl_->value.shape()));

  // Iterative post-order DFS: `order` ends with the root; reversed, every node comes before its inputs.
  std::vector<VarImplPtr<T>> order;
  std::unordered_set<VarImpl<T>*> visited;
  std::vector<std::pair<VarImplPtr<T>, size_t>> stack;
  stack.emplace_back(impl_, 0);
  visited.insert(impl_.get());
  while (!stack.empty()) {
    auto& [v, next] = stack.back();
    const bool has_node = static_cast<bool>(v->grad_fn);
    if (has_node && next < v->grad_fn->inputs.size()) {
      const VarImplPtr<T>& in = v->grad_fn->inputs[next++];
      if (in && in->requires_grad && visited.insert(in.get()).second) stack.emplace_back(in, 0);
      continue;
    }
    order.push_back(v);
    stack.pop_back();
  }

  accumulate_grad(impl_->grad, root_grad);
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    VarImpl<T>& v = **it;
    if (!v.grad_fn) continue;
    if (v.grad.defined()) {
      GradSink<T> sink(*v.grad_fn);
      v.grad_fn->backward(v.grad, sink);
    }
    if (!v.retain_grad) v.grad = TensorT<T>();
    if (!keep_graph) {
      // `order` still owns every variable, so dropping the node cannot cascade into a deep destruction chain.
      v.grad_fn.reset();
      v.graph_released = true;
    }
  }
}

template <typename T>
VariableT<T> make_result(TensorT<T> value, const std::vector<VariableT<T>>& inputs, BackwardFn<T> backward,
                         const char* op) {
  VariableT<T> out(std::move(value), false);
  if (!g_grad_enabled) return out;
  bool any = false;
  for (const auto& in : inputs) any = any || in.requires_grad();
  if (!any) return out;
  auto node = std::make_shared<Node<T>>();
  node->op = op;
  node->backward = std::move(backward);
  node->inputs.reserve(inputs.size());
  node->needs_grad.reserve(inputs.size());
  for (const auto& in : inputs) {
    node->inputs.push_back(in.defined() ? in.impl() : nullptr);
    node->needs_grad.push_back(in.requires_grad());
  }
  out.impl()->requires_grad = true;
  out.impl()->grad_fn = std::move(node);
  return out;
}

#define AFFCTX_INSTANTIATE_ENGINE(T)                                                                       \
  template void accumulate_grad<T>(TensorT<T>&, const TensorT<T>&);                                        \
  template class GradSink<T>;                                                                              \
  template struct Node<T>;                                                                                 \
  template class VariableT<T>;                                                                             \
  template VariableT<T> make_result<T>(TensorT<T>, const std::vector<VariableT<T>>&, BackwardFn<T>,        \
                                       const char*);
AFFCTX_INSTANTIATE_ENGINE(float)
AFFCTX_INSTANTIATE_ENGINE(double)

}  // namespace affctx
