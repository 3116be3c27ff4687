#include "autograd/flops.h"

namespace affctx {
namespace {

// Ops run their graph code on the thread that calls them (only their kernels fork), so one counter per thread
// sees every op of the network's forward without atomics.
thread_local FlopScope* innermost = nullptr;

}  // namespace

FlopScope::FlopScope() : parent_(innermost) { innermost = this; }

FlopScope::~FlopScope() {
  innermost = parent_;
  if (parent_) parent_->flops_ += flops_;
}

void count_flops(double flops) {
  if (innermost) innermost->flops_ += flops;
}

}  // namespace affctx
