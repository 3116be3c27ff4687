// Step learning-rate schedule, counted in iterations (the trainer turns "every 2 epochs" into iterations):
//   lr(iter) = base_lr * gamma^floor(iter / step_iters)
// with an optional linear warm-up over the first warmup_iters iterations, rising from
// warmup_start_factor * lr(iter) to lr(iter). `iter` is the 0-based index of the iteration about to run.
#pragma once

#include <cstdint>

namespace affctx {
namespace train {

struct StepScheduleOptions {
  double base_lr = 0.001;
  double gamma = 0.1;
  int64_t step_iters = 0;  // 0: no decay
  int64_t warmup_iters = 0;
  double warmup_start_factor = 0.1;
};

class StepSchedule {
 public:
  // Throws std::invalid_argument for a non-positive base_lr or gamma, negative iteration counts or a start factor
  // outside (0, 1].
  explicit StepSchedule(StepScheduleOptions options);
  double lr_at(int64_t iter) const;
  const StepScheduleOptions& options() const { return options_; }

 private:
  StepScheduleOptions options_;
};

}  // namespace train
}  // namespace affctx
