// SGD step values worked out by hand: momentum, weight decay, multipliers, frozen groups, clipping, state.
#include <gtest/gtest.h>

#include <cmath>

#include "temp_dir.h"
#include "train/sgd.h"
#include "train/weight_average.h"

namespace affctx {
namespace train {
namespace {

Variable param(std::initializer_list<float> values) {
  std::vector<float> v(values);
  return Variable(Tensor::from_data({static_cast<int64_t>(v.size())}, v.data(), static_cast<int64_t>(v.size())),
                  true);
}

void set_grad(Variable& p, std::initializer_list<float> values) {
  std::vector<float> v(values);
  p.mutable_grad() = Tensor::from_data(p.shape(), v.data(), static_cast<int64_t>(v.size()));
}

TEST(Sgd, MomentumAndWeightDecayFollowThePyTorchForm) {
  Variable w = param({1.0f, -2.0f});
  Sgd sgd({{"w", w}}, SgdOptions{0.9f, 0.1f, 0.0f});
  set_grad(w, {0.5f, 1.0f});
  sgd.step(0.1f);
  // v = g + wd*w = [0.5+0.1, 1-0.2] = [0.6, 0.8]; w -= 0.1*v
  EXPECT_NEAR(w.value()[0], 1.0f - 0.06f, 1e-6);
  EXPECT_NEAR(w.value()[1], -2.0f - 0.08f, 1e-6);
  set_grad(w, {0.5f, 1.0f});
  sgd.step(0.1f);
  // v = 0.9*[0.6, 0.8] + [0.5 + 0.1*0.94, 1 + 0.1*(-2.08)] = [0.54+0.594, 0.72+0.792]
  EXPECT_NEAR(w.value()[0], 0.94f - 0.1f * (0.54f + 0.594f), 1e-6);
  EXPECT_NEAR(w.value()[1], -2.08f - 0.1f * (0.72f + 0.792f), 1e-6);
  ASSERT_EQ(sgd.state().size(), 1u);
  EXPECT_NEAR(sgd.state()[0].second[0], 1.134f, 1e-6);
}

TEST(Sgd, GroupMultipliersUseTheLongestMatchingPrefix) {
  Variable a = param({1.0f}), b = param({1.0f}), c = param({1.0f});
  Sgd sgd({{"backbone.conv1.weight", a}, {"backbone.conv10.weight", b}, {"head.bias", c}}, SgdOptions{0.0f, 1.0f, 0.0f},
          {{"backbone", 2.0f, 1.0f}, {"backbone.conv1", 0.5f, 1.0f}, {"head.bias", 1.0f, 0.0f}});
  EXPECT_FLOAT_EQ(sgd.lr_mult("backbone.conv1.weight"), 0.5f);
  EXPECT_FLOAT_EQ(sgd.lr_mult("backbone.conv10.weight"), 2.0f);  // "conv1" must not match "conv10"
  EXPECT_FLOAT_EQ(sgd.decay_mult("head.bias"), 0.0f);
  set_grad(a, {1.0f});
  set_grad(b, {1.0f});
  set_grad(c, {1.0f});
  sgd.step(0.1f);
  EXPECT_NEAR(a.value()[0], 1.0f - 0.1f * 0.5f * 2.0f, 1e-6);  // (g + wd*w) = 2
  EXPECT_NEAR(b.value()[0], 1.0f - 0.1f * 2.0f * 2.0f, 1e-6);
  EXPECT_NEAR(c.value()[0], 1.0f - 0.1f * 1.0f, 1e-6);  // decay_mult 0: gradient only
}

TEST(Sgd, FrozenParametersAreNotUpdatedAndKeepNoMomentum) {
  Variable frozen = param({1.0f}), live = param({1.0f});
  Sgd sgd({{"backbone.conv1.weight", frozen}, {"head.weight", live}}, SgdOptions{},
          {{"backbone.conv1", 0.0f, 1.0f}});
  EXPECT_TRUE(sgd.frozen("backbone.conv1.weight"));
  EXPECT_FALSE(sgd.frozen("head.weight"));
  set_grad(frozen, {1.0f});
  set_grad(live, {1.0f});
  const SgdStepStats stats = sgd.step(0.1f);
  EXPECT_EQ(stats.updated, 1);
  EXPECT_FLOAT_EQ(frozen.value()[0], 1.0f);
  EXPECT_NE(live.value()[0], 1.0f);
  ASSERT_EQ(sgd.state().size(), 1u);
  EXPECT_EQ(sgd.state()[0].first, "head.weight");
  sgd.disable_frozen_gradients();
  EXPECT_FALSE(frozen.requires_grad());
  EXPECT_TRUE(live.requires_grad());
}

TEST(Sgd, SkipsParametersWithoutGradientAndZeroGradDropsThem) {
  Variable a = param({1.0f}), b = param({3.0f});
  Sgd sgd({{"a", a}, {"b", b}}, SgdOptions{});
  set_grad(a, {1.0f});
  EXPECT_EQ(sgd.step(0.1f).updated, 1);
  EXPECT_FLOAT_EQ(b.value()[0], 3.0f);
  sgd.zero_grad();
  EXPECT_FALSE(a.grad().defined());
  EXPECT_EQ(sgd.step(0.1f).updated, 0);
}

TEST(Sgd, ClipsTheGlobalGradientNorm) {
  Variable a = param({0.0f, 0.0f}), b = param({0.0f});
  Sgd sgd({{"a", a}, {"b", b}}, SgdOptions{0.0f, 0.0f, 1.0f});
  set_grad(a, {3.0f, 0.0f});
  set_grad(b, {4.0f});  // global norm 5 -> scaled by 1/5
  const SgdStepStats stats = sgd.step(1.0f);
  EXPECT_NEAR(stats.grad_norm, 5.0, 1e-9);
  EXPECT_TRUE(stats.clipped);
  EXPECT_NEAR(a.value()[0], -0.6f, 1e-6);
  EXPECT_NEAR(b.value()[0], -0.8f, 1e-6);
  set_grad(a, {0.3f, 0.0f});
  set_grad(b, {0.4f});
  EXPECT_FALSE(sgd.step(1.0f).clipped);  // under the limit: untouched
  EXPECT_NEAR(a.value()[0], -0.9f, 1e-6);
}

TEST(Sgd, NonFiniteGradientThrowsBeforeAnyUpdate) {
  Variable a = param({1.0f}), b = param({1.0f});
  Sgd sgd({{"a", a}, {"layer.b", b}}, SgdOptions{});
  set_grad(a, {1.0f});
  set_grad(b, {std::nanf("")});
  const std::string message = error_of<std::runtime_error>([&] { sgd.step(0.1f); });
  EXPECT_NE(message.find("layer.b"), std::string::npos) << message;
  EXPECT_FLOAT_EQ(a.value()[0], 1.0f);
}

TEST(Sgd, StateRoundTripAndMismatchesReportedTogether) {
  Variable a = param({1.0f, 2.0f});
  Sgd first({{"a", a}}, SgdOptions{});
  set_grad(a, {1.0f, 1.0f});
  first.step(0.1f);
  NamedTensors saved;
  for (auto& [name, t] : first.state()) saved.emplace_back(name, t.clone());

  Variable a2 = param({1.0f, 2.0f}), f = param({0.0f});
  Sgd second({{"a", a2}, {"frozen", f}}, SgdOptions{}, {{"frozen", 0.0f, 1.0f}});
  second.load_state(saved);
  ASSERT_EQ(second.state().size(), 1u);
  EXPECT_FLOAT_EQ(second.state()[0].second[1], saved[0].second[1]);

  NamedTensors bad = {{"nope", Tensor({1})}, {"a", Tensor({3})}, {"frozen", Tensor({1})}};
  const std::string message = error_of<std::runtime_error>([&] { second.load_state(bad); });
  EXPECT_NE(message.find("nope"), std::string::npos) << message;
  EXPECT_NE(message.find("a: shape [3]"), std::string::npos) << message;
  EXPECT_NE(message.find("frozen"), std::string::npos) << message;
}

TEST(Sgd, RejectsBadOptions) {
  Variable a = param({1.0f});
  EXPECT_THROW(Sgd({{"a", a}, {"a", a}}, SgdOptions{}), std::invalid_argument);
  EXPECT_THROW(Sgd({{"a", a}}, SgdOptions{1.0f, 0.0f, 0.0f}), std::invalid_argument);
  EXPECT_THROW(Sgd({{"a", a}}, SgdOptions{}, {{"a", -1.0f, 1.0f}}), std::invalid_argument);
}

TEST(WeightAverage, FollowsTheWeightsWithTheWarmedUpDecay) {
  Variable w = param({1.0f, -2.0f});
  WeightAverage average({{"w", w}}, 0.99);
  EXPECT_DOUBLE_EQ(average.decay_at(1), 2.0 / 11.0);  // (1 + t) / (10 + t) while it is below the decay
  EXPECT_DOUBLE_EQ(average.decay_at(100000), 0.99);
  w.mutable_value()[0] = 3.0f;
  w.mutable_value()[1] = 0.0f;
  average.update(1);
  const float d = 2.0f / 11.0f;
  EXPECT_NEAR(average.tensors()[0].second[0], d * 1.0f + (1 - d) * 3.0f, 1e-6);
  EXPECT_NEAR(average.tensors()[0].second[1], d * -2.0f, 1e-6);
  EXPECT_FLOAT_EQ(w.value()[0], 3.0f) << "the weights themselves are untouched";

  // Restoring: every parameter by name and shape, or an error naming the source and each problem.
  WeightAverage restored({{"w", w}}, 0.99);
  restored.load(average.tensors(), "ckpt.h5");
  EXPECT_FLOAT_EQ(restored.tensors()[0].second[0], average.tensors()[0].second[0]);
  try {
    restored.load({{"v", Tensor(Shape{2})}}, "ckpt.h5");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ckpt.h5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("w: missing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(restored.load({{"w", Tensor(Shape{3})}}, "ckpt.h5"), std::runtime_error);
  EXPECT_THROW(WeightAverage({{"w", w}}, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace train
}  // namespace affctx
