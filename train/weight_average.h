// Exponential moving average of the network's weights (Polyak averaging), kept beside the optimizer when
// solver.ema_decay > 0. After optimizer step t the average moves towards the weights by 1 - d_t, with
// d_t = min(decay, (1 + t) / (10 + t)): early steps average over a short window, so the average is not pulled
// back towards the random initialisation. GroupNorm keeps no running statistics, so the parameters are the whole
// model state and the average is a complete network.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "layers/module.h"
#include "model/weights_io.h"

namespace affctx::train {

class WeightAverage {
 public:
  // Starts at the parameters' current values. decay in (0, 1).
  WeightAverage(const std::vector<NamedParameter>& params, double decay);

  // Folds in the parameters after optimizer step `step` (1-based, counted over the whole run).
  void update(int64_t step);
  // The averaged tensors, named as the parameters (shared with the average: clone before mutating).
  const NamedTensors& tensors() const { return average_; }
  // The average restored from a checkpoint; throws std::runtime_error naming `source` and every missing or
  // mis-shaped parameter.
  void load(const NamedTensors& saved, const std::string& source);

  // Checkpoints keep the average in their optimizer group, each tensor's name behind kAveragePrefix:
  // append_to adds it to an optimizer state, take_from moves it out of one (leaving the momentum buffers) and
  // returns it under the parameters' names (empty when the checkpoint holds no average).
  void append_to(NamedTensors* optimizer_state) const;
  static NamedTensors take_from(NamedTensors* optimizer_state);
  // The decay used at `step`.
  double decay_at(int64_t step) const;

 private:
  std::vector<NamedParameter> params_;
  NamedTensors average_;
  double decay_;
};

inline constexpr const char* kAveragePrefix = "average.";

}  // namespace affctx::train
