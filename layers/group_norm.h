// Group normalisation (Wu & He 2018): per sample, the channels are split into groups and each group is
// normalised to zero mean and unit variance over its channels and pixels, then scaled and shifted per channel.
// It does not depend on the batch, so it works for one image per iteration and for RoI batches alike. Not part of
// AffContext: the CPU-scale configs enable it (model.norm: group) because a plain VGG-16 + mask head trained from
// scratch, without ImageNet weights, learns its second stage very slowly without normalisation.
#pragma once

#include "layers/module.h"
#include "autograd/ops.h"

namespace affctx {

// x: [N, C, H, W]; gamma, beta: [C] -> [N, C, H, W]. C must be divisible by groups. Composed of primitive ops, so
// its gradient is theirs (and is gradient-checked in double).
template <typename T>
Var<T> group_norm(const Var<T>& x, int groups, const Var<T>& gamma, const Var<T>& beta, double eps = 1e-5);

class GroupNorm : public Module {
 public:
  // groups is reduced to the largest divisor of channels not above it.
  GroupNorm(int channels, int groups);
  Variable forward(const Variable& x) const { return group_norm(x, groups_, gamma_, beta_); }
  int groups() const { return groups_; }

 private:
  int groups_;
  Variable gamma_, beta_;
};

}  // namespace affctx
