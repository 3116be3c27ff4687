// A training step frees everything it allocates: 1,000 forward+backward passes leave live tensor storage where
// it started (graph nodes, saved tensors and gradients all released).
#include "op_test_util.h"

namespace affctx {
namespace {

using testing::random_tensor;

// One step of a tiny classifier written with the ops of this folder only: a linear layer as mul + sum,
// a bias, relu, dropout, log-softmax-based losses, and shape ops.
void train_step(const Variable& w, const Variable& b, const Tensor& x, const std::vector<int>& labels, Rng& rng) {
  Variable xv(x);                                                      // [N, in]
  Variable prod = mul(reshape(xv, {8, 1, 6}), reshape(w, {1, 4, 6}));  // [N, out, in]
  Variable h = relu(add(sum(prod, {-1}), b));                          // [N, out]
  h = dropout(h, 0.2, true, rng);
  Variable both = concat<float>({slice(h, 1, 0, 2), index_select(h, 1, {2, 3})}, 1);
  Variable loss = add(softmax_cross_entropy(both, labels), mul_scalar(mean(softmax(both, 1)), 0.1));
  loss.backward();
}

TEST(Memory, ThousandStepsDoNotGrowLiveStorage) {
  Rng rng(1);
  Variable w(random_tensor({4, 6}, rng).cast<float>(), true);
  Variable b(random_tensor({4}, rng).cast<float>(), true);
  const Tensor x = random_tensor({8, 6}, rng).cast<float>();
  const std::vector<int> labels = {0, 1, 2, 3, -1, 1, 2, 0};
  train_step(w, b, x, labels, rng);  // the parameter gradients exist from here on
  w.zero_grad();
  b.zero_grad();
  const int64_t before = tensor_live_bytes();
  ASSERT_GT(before, 0);
  for (int i = 0; i < 1000; ++i) {
    train_step(w, b, x, labels, rng);
    ASSERT_TRUE(w.grad().defined());
    w.zero_grad();
    b.zero_grad();
  }
  EXPECT_EQ(tensor_live_bytes(), before);
}

TEST(Memory, LiveBytesCountAllocationsAndFrees) {
  const int64_t before = tensor_live_bytes();
  {
    Tensor t({1000});
    EXPECT_GE(tensor_live_bytes() - before, 4000);
    Tensor view = t.reshape({10, 100});  // shares storage: no new bytes
    EXPECT_LT(tensor_live_bytes() - before, 4000 + 64);
  }
  EXPECT_EQ(tensor_live_bytes(), before);
}

}  // namespace
}  // namespace affctx
