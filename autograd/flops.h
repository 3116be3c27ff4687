// An opt-in count of the floating-point operations of the heavy forward ops: conv2d, conv_transpose2d, linear,
// matmul and bmm add 2 per multiply-add (bias adds, elementwise ops and backward passes are not counted), so a
// benchmark can say how much work each part of a network does. A FlopScope counts what the ops called on its
// thread do while it lives. Scopes nest: a closing scope adds its count to the enclosing one. With no scope
// alive an op pays one thread-local load.
#pragma once

namespace affctx {

class FlopScope {
 public:
  FlopScope();
  ~FlopScope();  // adds total() to the enclosing scope, if any
  FlopScope(const FlopScope&) = delete;
  FlopScope& operator=(const FlopScope&) = delete;

  double total() const { return flops_; }

 private:
  friend void count_flops(double flops);
  double flops_ = 0;
  FlopScope* parent_;
};

// Called by the ops with the forward FLOPs they do; adds to this thread's innermost FlopScope, if any.
void count_flops(double flops);

}  // namespace affctx
